# End-to-end tests of the example programs, run as a user would run them by check_cli.py.
# Included from examples/CMakeLists.txt, where the programs are defined.

find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(sceto_cli_check "${CMAKE_CURRENT_LIST_DIR}/check_cli.py")
set(sceto_cli_scenarios "${PROJECT_SOURCE_DIR}/tests/fixtures/scenarios")
set(sceto_cli_work "${PROJECT_BINARY_DIR}/cli_tests")

# sceto_cli_test(name check program [check options...] -- [program arguments...])
function(sceto_cli_test name check program)
  add_test(NAME ${name}
    COMMAND "${Python3_EXECUTABLE}" "${sceto_cli_check}" ${check} --program $<TARGET_FILE:${program}>
            --work-dir "${sceto_cli_work}/${name}" ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS cli)
endfunction()

# The built-in cluttered lab is a full-size solve, about ten times slower under the sanitizers,
# which run the short scenarios instead.
if(NOT SCETO_SANITIZE)
  sceto_cli_test(sceto-plan.default_lab plan sceto-plan --rows 200 --expect-exit 0)
endif()
sceto_cli_test(sceto-plan.short_room plan sceto-plan --rows 40 --expect-exit 0
  -- --scenario "${sceto_cli_scenarios}/short_room.json")
sceto_cli_test(sceto-plan.open_room plan sceto-plan --rows 40 --expect-exit 0
  -- --scenario "${sceto_cli_scenarios}/open_room.json")
# A pillar near a wall: the paper's workspace penalty lets the plan pass outside the room, the
# workspace constraint keeps it in.
sceto_cli_test(sceto-plan.wall_gap_penalty plan sceto-plan --rows 40 --expect-exit 0 --leaves 0 0 4 3
  -- --scenario "${sceto_cli_scenarios}/wall_gap_penalty.json")
sceto_cli_test(sceto-plan.wall_gap_constraint plan sceto-plan --rows 40 --expect-exit 0 --within 0 0 4 3
  -- --scenario "${sceto_cli_scenarios}/wall_gap_constraint.json")
# A time limit far below the solve's stops it at the point reached, which is written with its
# verdict.
sceto_cli_test(sceto-plan.time_limit plan sceto-plan --rows 200 --expect-exit 3 --expect-status stopped
  -- --time-limit 0.001)
sceto_cli_test(sceto-plan.double_integrator_gaussian plan sceto-plan --rows 30 --expect-exit 0
  -- --scenario "${sceto_cli_scenarios}/double_integrator_gaussian.json")
# Teams: every pair apart at every sample and along every segment, checked from plan.csv. The
# paper's four drones are a full-size solve (optimised build only).
if(NOT SCETO_SANITIZE)
  sceto_cli_test(sceto-plan.four_drones team-plan sceto-plan --robots 4 --rows 200
    -- --scenario "${PROJECT_SOURCE_DIR}/examples/data/four_drones.json")
endif()
sceto_cli_test(sceto-plan.team_swap team-plan sceto-plan --robots 2 --rows 40
  -- --scenario "${sceto_cli_scenarios}/team_swap.json")
# The README's first command, with its own build of the paper's model (half a minute of compiling,
# optimised build only).
if(NOT SCETO_SANITIZE)
  add_test(NAME scripts.quickstart
    COMMAND "${Python3_EXECUTABLE}" "${sceto_cli_check}" quickstart --program "${PROJECT_SOURCE_DIR}/scripts/quickstart.sh"
            --work-dir "${sceto_cli_work}/quickstart" "--expect=a double integrator needs the programs built for every model"
            -- --scenario "${sceto_cli_scenarios}/double_integrator_gaussian.json")
  set_tests_properties(scripts.quickstart PROPERTIES LABELS cli)
endif()
# Ctrl-C during a solve of 100 000 samples (10 000 first-order steps, 128 s in an optimised build)
# stops it after its step, within the check's 20 s: nothing written, and the directories made
# for --out taken away.
# A file the user makes in --out while the solve runs (stopped by its time limit) is kept, and the
# files placed before it (plan.svg is the last) are taken back.
sceto_cli_test(sceto-plan.file_appears appear sceto-plan "--ready=^sceto-plan: " --appear plan.svg
  "--expect=cannot write .*plan\\.svg: a file of that name appeared while the run was under way and is kept. pass --force"
  -- --scenario "${sceto_cli_scenarios}/long_room.json" --time-limit 2)
set(sceto_plan_interrupted "--expect=^sceto-plan: interrupted after [0-9]+ steps. nothing written$")
sceto_cli_test(sceto-plan.interrupt interrupt sceto-plan "--ready=^sceto-plan: " "${sceto_plan_interrupted}"
  -- --scenario "${sceto_cli_scenarios}/long_room.json" --inner first-order)
sceto_cli_test(sceto-plan.interrupt_existing interrupt sceto-plan "--ready=^sceto-plan: " "${sceto_plan_interrupted}"
  --existing plan.csv --signal TERM -- --scenario "${sceto_cli_scenarios}/long_room.json" --inner first-order --force)
sceto_cli_test(sceto-plan.no_overwrite no-overwrite sceto-plan
  -- --scenario "${sceto_cli_scenarios}/short_room.json" --quiet)

# Bad input: exit code 2, one message naming the problem, nothing written. The patterns avoid
# ';' and unbalanced brackets, which CMake's lists would split on or glue together.
# sceto_cli_bad_input(case pattern scenario-file [more program arguments...])
function(sceto_cli_bad_input case pattern scenario)
  sceto_cli_test(sceto-plan.bad_input.${case} bad-input sceto-plan "--expect=${pattern}"
    -- --scenario "${sceto_cli_scenarios}/${scenario}" ${ARGN})
endfunction()
sceto_cli_bad_input(missing_file "no_such_file\\.json: cannot open the file: No such file" no_such_file.json)
# A file that never ends is refused once it holds more than any scenario could.
if(EXISTS /dev/zero)
  sceto_cli_test(sceto-plan.bad_input.endless_file bad-input sceto-plan
    "--expect=^/dev/zero: holds more than 64 MiB, more than a scenario file could need$" -- --scenario /dev/zero)
endif()
sceto_cli_bad_input(time_limit_not_positive "--time-limit: must be a positive number of seconds, got 0" short_room.json
  --time-limit 0)
sceto_cli_bad_input(syntax_error "syntax_error\\.json: line 9, column 10: JSON syntax error" syntax_error.json)
sceto_cli_bad_input(duplicate_key
  "duplicate_key\\.json: line 9, column [0-9]+: the key 'gamma' is given twice in one object \\(first at line 9, column [0-9]+\\)"
  duplicate_key.json)
sceto_cli_bad_input(number_overflow "number_overflow\\.json: line 7, column 104: the number 6e400 is too large for a double"
  number_overflow.json)
sceto_cli_bad_input(number_underflow
  "number_underflow\\.json: line 5, column 130: the number 1e-400 is too small for a double \\(it would read as 0\\)"
  number_underflow.json)
sceto_cli_bad_input(nul_character "nul_character\\.json: line 12, column 1: a NUL character" nul_character.json)
sceto_cli_bad_input(covariance_not_symmetric
  "covariance_not_symmetric\\.json: target\\.components\\[1\\]\\.covariance: covariance must be symmetric$" covariance_not_symmetric.json)
sceto_cli_bad_input(nul_escaped "nul_escaped\\.json: line 5, column [0-9]+: a string that holds a NUL character" nul_escaped.json)
sceto_cli_bad_input(workspace_bound "workspace_bound\\.json: workspace\\.bound: must be one of 'penalty', 'constraint', got 'wall'"
  workspace_bound.json)
sceto_cli_bad_input(unknown_key "unknown_key\\.json: unknown key 'obstacles\\[0\\]\\.centre_x'" unknown_key.json)
sceto_cli_bad_input(wrong_type "wrong_type\\.json: horizon: must be an integer, got a string" wrong_type.json)
sceto_cli_bad_input(gamma_too_large "gamma_too_large\\.json: safety\\.gamma: gamma must lie in \\(0, 1., got 1\\.5"
  gamma_too_large.json)
sceto_cli_bad_input(gamma_zero "gamma_zero\\.json: safety\\.gamma: gamma must lie in \\(0, 1., got 0" gamma_zero.json)
sceto_cli_bad_input(gamma_option "--gamma: gamma must lie in \\(0, 1., got 1\\.5" short_room.json --gamma 1.5)
sceto_cli_bad_input(negative_extent
  "negative_extent\\.json: obstacles\\[0\\]\\.half_extents\\[0\\]: must be positive, got -0\\.4" negative_extent.json)
sceto_cli_bad_input(p_below_two "p_below_two\\.json: obstacles\\[0\\]\\.p: must be at least 2, got 1\\.5" p_below_two.json)
sceto_cli_bad_input(horizon_too_short "horizon_too_short\\.json: horizon: must lie in \\[2, [0-9]+\\], got 1"
  horizon_too_short.json)
sceto_cli_bad_input(horizon_out_of_range
  "horizon_out_of_range\\.json: horizon: must lie in \\[2, [0-9]+\\], got 1e\\+20" horizon_out_of_range.json)
sceto_cli_bad_input(dt_zero "dt_zero\\.json: dt: must be positive, got 0" dt_zero.json)
sceto_cli_bad_input(unsupported_modes "unsupported_modes\\.json: modes_per_axis: must be one of 4, 8, 12, 16, got 10"
  unsupported_modes.json)
sceto_cli_bad_input(start_outside_workspace
  "start_outside_workspace\\.json: robot\\.start: \\(-0\\.5, 1\\.5\\) lies outside the workspace \\[0, 4\\] x \\[0, 3\\]"
  start_outside_workspace.json)
sceto_cli_bad_input(start_inside_obstacle
  "start_inside_obstacle\\.json: robot\\.start: \\(2\\.1, 1\\.4\\) lies inside obstacle 'block' \\(obstacles\\[0\\]\\) or its buffer: h = -0\\.[0-9]+ < 0"
  start_inside_obstacle.json)
sceto_cli_bad_input(team_goal_inside_obstacle
  "team_goal_inside_obstacle\\.json: robots\\[1\\]\\.goal: \\(2\\.45, 1\\.3\\) lies inside obstacle 'block' \\(obstacles\\[1\\]\\) or its buffer"
  team_goal_inside_obstacle.json)
sceto_cli_bad_input(obstacle_too_small
  "obstacle_too_small\\.json: obstacles\\[1\\]: radius \\+ buffer must be at least 1e-09, got 1e-10"
  obstacle_too_small.json)
sceto_cli_bad_input(control_bound_too_large
  "control_bound_too_large\\.json: robot\\.control_bound: must be at most 1e\\+100, got 1e\\+101"
  control_bound_too_large.json)
sceto_cli_bad_input(weight_too_large
  "weight_too_large\\.json: weights\\.ergodic: must be at most 1e\\+100, got 1e\\+200"
  weight_too_large.json)
sceto_cli_bad_input(obstacle_too_far
  "obstacle_too_far\\.json: obstacles\\[1\\]: obstacle 'far' lies too far from the workspace: h = [0-9.e+]+ at its corner \\(0, 0\\), beyond 1e\\+100"
  obstacle_too_far.json)
sceto_cli_bad_input(team_without_separation
  "team_without_separation\\.json: the document: a team of 2 robots needs 'separation'" team_without_separation.json)
sceto_cli_bad_input(separation_single_robot
  "separation_single_robot\\.json: separation: applies to a team of at least two robots" separation_single_robot.json)
sceto_cli_bad_input(separation_too_small
  "separation_too_small\\.json: separation: must be at least 3e-08, 1e-08 of the workspace's narrowest extent, got 1e-09"
  separation_too_small.json)
sceto_cli_bad_input(team_mixed_dynamics
  "team_mixed_dynamics\\.json: robots\\[1\\]: dynamics double_integrator differs from robots\\[0\\]'s single_integrator"
  team_mixed_dynamics.json)
sceto_cli_bad_input(team_too_large "team_too_large\\.json: robots: holds 5 robots.* at most 4" team_too_large.json)
sceto_cli_bad_input(team_starts_too_close
  "team_starts_too_close\\.json: robots\\[1\\]\\.start: \\(0\\.55, 1\\.2\\) lies 0\\.05[0-9]* from robots\\[0\\]\\.start, closer than the separation 0\\.1"
  team_starts_too_close.json)
sceto_cli_bad_input(robot_and_robots "robot_and_robots\\.json: the document: give either 'robot' or 'robots', not both"
  robot_and_robots.json)
# 400 000 keys, once some three minutes' reading: now well under a second, refused by the key
# above them (the bound leaves room for the sanitizers).
sceto_cli_test(sceto-plan.bad_input.many_keys bad-input sceto-plan "--expect=many_keys\\.json: .*unknown key 'junk'"
  --many-keys 400000 --within-seconds 20)
sceto_cli_test(sceto-plan.bad_input.unknown_method bad-input sceto-plan "--expect=--method"
  -- --method dcbf)
sceto_cli_test(sceto-plan.bad_input.existing_outputs bad-input sceto-plan --existing summary.json
  "--expect=summary\\.json already exists.*pass --force"
  -- --scenario "${sceto_cli_scenarios}/short_room.json")
# A symbolic link to nothing is a file the run would create through it.
sceto_cli_test(sceto-plan.bad_input.existing_link bad-input sceto-plan --existing-link plan.csv
  "--expect=plan\\.csv already exists.*pass --force"
  -- --scenario "${sceto_cli_scenarios}/short_room.json")
# Where the files cannot go is found before the plan is made.
sceto_cli_test(sceto-plan.bad_input.out_under_file bad-input sceto-plan --out-under-file
  "--expect=cannot create .*a_file/out: Not a directory"
  -- --scenario "${sceto_cli_scenarios}/short_room.json")
# An empty path (an unset shell variable) is not a request for the built-in lab.
sceto_cli_test(sceto-plan.bad_input.empty_scenario bad-input sceto-plan "--expect=--scenario: the path is empty"
  -- --scenario <empty>)
# Nor is an empty number a 0.
sceto_cli_test(sceto-plan.bad_input.empty_gamma bad-input sceto-plan "--expect=^sceto-plan: --gamma: the value is empty"
  -- --gamma <empty>)
# All files or none: plan.svg, written last, exceeds the limit, and the three before it stay
# unwritten too.
sceto_cli_test(sceto-plan.write_failure write-failure sceto-plan --existing plan.csv --existing summary.json
  --file-size-limit 8192 "--expect=cannot write .*plan\\.svg: File too large"
  -- --scenario "${sceto_cli_scenarios}/short_room.json" --force --quiet)
# The same into directories the run creates: it takes them away again.
sceto_cli_test(sceto-plan.write_failure_new_directory write-failure sceto-plan
  --file-size-limit 8192 "--expect=cannot write .*plan\\.svg: File too large"
  -- --scenario "${sceto_cli_scenarios}/short_room.json" --quiet)
sceto_cli_test(sceto-gamma-sweep.quiet gamma-sweep sceto-gamma-sweep -- --quiet)
sceto_cli_test(sceto-gamma-sweep.bad_input.existing_outputs bad-input sceto-gamma-sweep --existing gamma_sweep.csv
  --existing gamma_metric.svg "--expect=gamma_sweep\\.csv and .*gamma_metric\\.svg already exist.*pass --force")

# The Monte-Carlo study: a 3-trial variant of the full-size lab plans (optimised build only),
# and its bad input.
if(TARGET sceto-monte-carlo)
  if(NOT SCETO_SANITIZE)
    sceto_cli_test(sceto-monte-carlo.three_trials monte-carlo sceto-monte-carlo --trials 3 -- --trials 3 --quiet)
    # The diagnostic options, recorded in summary.json: the paper's own solver, slower flights
    # and the workspace as a constraint.
    sceto_cli_test(sceto-monte-carlo.diagnostics monte-carlo sceto-monte-carlo --trials 1
      -- --trials 1 --inner first-order --time-scale 4 --workspace-constraint --quiet)
  endif()
  # Ctrl-C once the first trial's progress line is out: the study stops in the next.
  if(NOT SCETO_SANITIZE)
    sceto_cli_test(sceto-monte-carlo.interrupt interrupt sceto-monte-carlo "--ready= trials +collision-free" --ready-on-stderr
      "--expect=^sceto-monte-carlo: interrupted in trial [0-9]+ of 50. nothing written$")
  endif()
  sceto_cli_test(sceto-monte-carlo.bad_input.trials bad-input sceto-monte-carlo
    "--expect=--trials: must lie in \\[1, 100000\\], got 0" -- --trials 0)
  sceto_cli_test(sceto-monte-carlo.bad_input.gamma bad-input sceto-monte-carlo
    "--expect=--gamma: gamma must lie in \\(0, 1., got 0" -- --gamma 0)
  sceto_cli_test(sceto-monte-carlo.bad_input.time_scale bad-input sceto-monte-carlo
    "--expect=--time-scale: must lie in \\[1, 100\\], got 0.5" -- --time-scale 0.5)
  sceto_cli_test(sceto-monte-carlo.bad_input.empty_trials bad-input sceto-monte-carlo
    "--expect=--trials: the value is empty" -- --trials <empty>)
  sceto_cli_test(sceto-monte-carlo.bad_input.existing_outputs bad-input sceto-monte-carlo --existing table.md
    "--expect=table\\.md already exists.*pass --force" -- --trials 1)
endif()
