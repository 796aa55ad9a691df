# End-to-end tests of sceto-crazyflie without a Crazyflie, by check_crazyflie.py: dry runs
# decoded and compared with the plan, refused plans, corrupted streams, a missing device, and
# flights against a pseudo-terminal that plays the Crazyflie.
# Included from examples/CMakeLists.txt, where the program is defined.

find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(sceto_crazyflie_check "${CMAKE_CURRENT_LIST_DIR}/check_crazyflie.py")
set(sceto_crazyflie_plans "${PROJECT_SOURCE_DIR}/tests/fixtures/crazyflie")
set(sceto_crazyflie_work "${PROJECT_BINARY_DIR}/cli_tests")

# sceto_crazyflie_test(name check [check options...] -- [program arguments...])
function(sceto_crazyflie_test name check)
  add_test(NAME sceto-crazyflie.${name}
    COMMAND "${Python3_EXECUTABLE}" "${sceto_crazyflie_check}" ${check} --program $<TARGET_FILE:sceto-crazyflie>
            --work-dir "${sceto_crazyflie_work}/sceto-crazyflie.${name}" ${ARGN})
  set_tests_properties(sceto-crazyflie.${name} PROPERTIES LABELS cli TIMEOUT 60)
endfunction()

sceto_crazyflie_test(dry_run_cpx dry-run --plan "${sceto_crazyflie_plans}/short_plan.csv"
  -- --plan "${sceto_crazyflie_plans}/short_plan.csv")
sceto_crazyflie_test(dry_run_syslink dry-run --plan "${sceto_crazyflie_plans}/short_plan.csv" --framing syslink
  --altitude 0.5 -- --plan "${sceto_crazyflie_plans}/short_plan.csv" --framing syslink --altitude 0.5)
sceto_crazyflie_test(dry_run_double_integrator dry-run --plan "${sceto_crazyflie_plans}/double_integrator_plan.csv"
  -- --plan "${sceto_crazyflie_plans}/double_integrator_plan.csv" --geofence 0,1,0,1)
# A --geofence replaces the default workspace, which this plan leaves.
sceto_crazyflie_test(dry_run_wider_geofence dry-run --plan "${sceto_crazyflie_plans}/outside_geofence.csv"
  -- --plan "${sceto_crazyflie_plans}/outside_geofence.csv" --geofence 0,4,0,2)
sceto_crazyflie_test(dry_run_robot_1 dry-run --plan "${sceto_crazyflie_plans}/two_robots.csv" --robot 1
  -- --plan "${sceto_crazyflie_plans}/two_robots.csv" --robot 1)
# A byte-order mark before the header is not part of it.
sceto_crazyflie_test(dry_run_byte_order_mark dry-run --plan "${sceto_crazyflie_plans}/short_plan.csv"
  -- --plan "${sceto_crazyflie_plans}/byte_order_mark.csv")
sceto_crazyflie_test(corrupt_stream corrupt -- --plan "${sceto_crazyflie_plans}/short_plan.csv")
sceto_crazyflie_test(decode_bad_crtp decode-bad-crtp)
sceto_crazyflie_test(decode_excludes decode-excludes)
sceto_crazyflie_test(dry_run_onto_plan dry-run-onto-plan --plan "${sceto_crazyflie_plans}/short_plan.csv")
sceto_crazyflie_test(dry_run_no_directory dry-run-no-directory --plan "${sceto_crazyflie_plans}/short_plan.csv")
sceto_crazyflie_test(no_device no-device -- --plan "${sceto_crazyflie_plans}/short_plan.csv")

# Refused plans: exit code 2, one message naming the line, no --dry-run file. The patterns
# avoid ';' and unbalanced brackets, which CMake's lists would split on or glue together.
# sceto_crazyflie_bad_plan(case pattern plan [more program arguments...])
function(sceto_crazyflie_bad_plan case pattern plan)
  sceto_crazyflie_test(bad_plan.${case} bad-plan "--expect=${pattern}"
    -- --plan "${sceto_crazyflie_plans}/${plan}" ${ARGN})
endfunction()
sceto_crazyflie_bad_plan(nan "nan\\.csv: line 3: x is nan, not a finite number" nan.csv)
sceto_crazyflie_bad_plan(nul_byte "nul_byte\\.csv: line 3: a NUL character, which a plan cannot hold$" nul_byte.csv)
sceto_crazyflie_bad_plan(outside_geofence
  "outside_geofence\\.csv: line 5: .x, y. = .3\\.6, 1. lies outside the geofence x in .0, 3\\.5., y in .-1, 3\\.5.$"
  outside_geofence.csv --geofence 0,3.5,-1,3.5)
sceto_crazyflie_bad_plan(outside_default_workspace
  "outside_geofence\\.csv: line 5: .x, y. = .3\\.6, 1. lies outside the default workspace x in .0, 3\\.5., y in .-1, 3\\.5.. pass --geofence for another"
  outside_geofence.csv)
# Speeds are quoted in four digits, or in as many more as keep them above the limit; the message
# names the control bound that would plan below it (a "." stands for its ";", which would split
# the CMake argument).
sceto_crazyflie_bad_plan(too_fast
  "too_fast\\.csv: line 4: the move from the previous sample takes 5 m/s, faster than --max-speed 2 m/s. plan with robot\\.control_bound 1\\.41 or less, or pass a higher --max-speed$"
  too_fast.csv)
# A double integrator's control bound limits its acceleration, not its speed: no advice. A team's
# bound is under robots.
sceto_crazyflie_bad_plan(too_fast_double_integrator
  "too_fast_double_integrator\\.csv: line 3: the move from the previous sample takes 5 m/s, faster than --max-speed 2 m/s$"
  too_fast_double_integrator.csv)
sceto_crazyflie_bad_plan(too_fast_team
  "too_fast_team\\.csv: line 3: .* faster than --max-speed 2 m/s. plan with robots\\[i\\]\\.control_bound 1\\.41 or less"
  too_fast_team.csv)
sceto_crazyflie_bad_plan(barely_too_fast
  "barely_too_fast\\.csv: line 3: the move from the previous sample takes 2\\.000001 m/s, faster than --max-speed 2 m/s"
  barely_too_fast.csv)
sceto_crazyflie_bad_plan(speed_limit_option "short_plan\\.csv: line 5: .* takes 1\\.414 m/s, faster than --max-speed 1\\.2 m/s"
  short_plan.csv --max-speed 1.2)
# short_plan.csv moves at most 1.41 m/s at its own pace; at --time-scale 0.5 it flies twice as fast.
sceto_crazyflie_bad_plan(speed_at_time_scale
  "short_plan\\.csv: line 3: .* takes 2\\.236 m/s at --time-scale 0\\.5, faster than --max-speed 2 m/s. plan with robot\\.control_bound 0\\.7 or less"
  short_plan.csv --time-scale 0.5)
sceto_crazyflie_bad_plan(wrong_header "wrong_header\\.csv: line 1: expected the header step,t,x,y,ux,uy" wrong_header.csv)
sceto_crazyflie_bad_plan(missing_field "missing_field\\.csv: line 3: expected 6 fields, got 5" missing_field.csv)
sceto_crazyflie_bad_plan(uneven_time "uneven_time\\.csv: line 4: the time step 0\\.15 s differs from the plan's first, 0\\.1 s"
  uneven_time.csv)
sceto_crazyflie_bad_plan(missing_file "no_such_plan\\.csv: cannot open the file" no_such_plan.csv)
if(EXISTS /dev/zero)
  sceto_crazyflie_test(bad_plan.endless_file bad-plan "--expect=/dev/zero: holds more than 256 MiB, more than a plan could need"
    -- --plan /dev/zero)
endif()
sceto_crazyflie_bad_plan(robot_not_in_plan "two_robots\\.csv: --robot 2: the plan has no rows for robot 2 .its robots are 0, 1."
  two_robots.csv --robot 2)
sceto_crazyflie_bad_plan(robot_without_column "short_plan\\.csv: --robot 1: the plan has no robot column"
  short_plan.csv --robot 1)
# A plan cut short, at a row's end or inside its last row, is not flown in part.
sceto_crazyflie_bad_plan(cut_short
  "cut_short\\.csv: line 4: the last sample has a control, where sceto-plan leaves it empty" cut_short.csv)
sceto_crazyflie_bad_plan(no_final_newline "no_final_newline\\.csv: line 5: the file does not end with a newline"
  no_final_newline.csv)
# An empty --geofence (an unset shell variable) is not the default workspace.
sceto_crazyflie_bad_plan(empty_geofence "--geofence: expected xmin,xmax,ymin,ymax, got ''" short_plan.csv --geofence <empty>)
sceto_crazyflie_bad_plan(empty_altitude "--altitude: the value is empty" short_plan.csv --altitude <empty>)
sceto_crazyflie_bad_plan(bad_geofence "--geofence: expected xmin < xmax and ymin < ymax" short_plan.csv --geofence 1,0,0,1)
sceto_crazyflie_bad_plan(bad_altitude "--altitude: must lie in .0\\.01, 2. m, got -0\\.4" short_plan.csv --altitude -0.4)
# A height that a 32-bit float rounds to the floor.
sceto_crazyflie_bad_plan(tiny_altitude "--altitude: must lie in .0\\.01, 2. m, got 1e-300" short_plan.csv --altitude 1e-300)
# Beyond 1e4 m a float's spacing passes a millimetre, and beyond 3.4e38 it overflows.
sceto_crazyflie_bad_plan(huge_geofence "--geofence: '1e39' lies beyond \\+-10000 m" short_plan.csv --geofence 0,1e39,0,1)

# Refused before the device is opened: a missing device would exit with 1, and a pseudo-terminal
# that offers clear-to-send receives nothing.
sceto_crazyflie_test(refused_before_open refused-before-open "--expect=too_fast\\.csv: line 4: .* faster than --max-speed"
  -- --plan "${sceto_crazyflie_plans}/too_fast.csv")

# Against a pseudo-terminal that plays the Crazyflie, at the plan's own pace: 0.1 s between
# setpoints leaves Ctrl-C room on a loaded machine.
sceto_crazyflie_test(interrupt_lands interrupt
  -- --plan "${sceto_crazyflie_plans}/short_plan.csv")
sceto_crazyflie_test(second_interrupt_stops interrupt --presses 2
  -- --plan "${sceto_crazyflie_plans}/short_plan.csv")
# A kill or a closed terminal lands the Crazyflie too, where it would otherwise end the program
# in flight; a signal ignored from the start (nohup) stays ignored.
sceto_crazyflie_test(sigterm_lands interrupt --signal TERM
  -- --plan "${sceto_crazyflie_plans}/short_plan.csv")
sceto_crazyflie_test(hangup_lands interrupt --signal HUP
  -- --plan "${sceto_crazyflie_plans}/short_plan.csv")
sceto_crazyflie_test(hangup_twice_lands interrupt --signal HUP --presses 2
  -- --plan "${sceto_crazyflie_plans}/short_plan.csv")
sceto_crazyflie_test(ignored_hangup_flies_on interrupt --signal HUP --ignored
  -- --plan "${sceto_crazyflie_plans}/short_plan.csv")
# The first clear-to-send comes 1.5 s late, longer than the whole flight at --time-scale 0.5.
sceto_crazyflie_test(paced_after_slow_handshake paced --delay 1.5 --time-scale 0.5
  -- --plan "${sceto_crazyflie_plans}/short_plan.csv" --time-scale 0.5 --max-speed 3)
sceto_crazyflie_test(interrupt_during_handshake handshake-interrupt
  -- --plan "${sceto_crazyflie_plans}/short_plan.csv")
sceto_crazyflie_test(handshake_timeout handshake-timeout
  "--expect=link lost: no clear-to-send from the Crazyflie within 3000 ms after opening the link$"
  -- --plan "${sceto_crazyflie_plans}/short_plan.csv")
# Bring-up, take-off and plan sample 1 are answered; sample 2 is not, so sample 3 waits in vain.
sceto_crazyflie_test(lost_link lost-link --answer 18
  "--expect=link lost: no clear-to-send from the Crazyflie within 500 ms after frame 19. streaming stopped at plan sample 3 of 4$"
  -- --plan "${sceto_crazyflie_plans}/short_plan.csv" --time-scale 0.5 --max-speed 3)
