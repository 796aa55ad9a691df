#!/usr/bin/env python3
"""Runs sceto's command-line programs as a user would and checks what they do.

  plan          the program exits with the expected code and writes plan.csv (header and one
                row per sample), summary.json (parses, states the verdict) and plan.svg (well
                formed XML)
  bad-input     the program exits with 2, prints one message matching a pattern on stderr,
                and writes nothing (files that existed before are left byte for byte)
                (--existing-link: a symbolic link to nothing there counts as a file; --out-under-file:
                --out names a directory inside a regular file; --many-keys: a generated scenario
                of that many objects under an unknown key; --within-seconds: a bound on the run)
  write-failure with a file size limit (and SIGXFSZ at its default action) the program cannot
                write its files: it exits with 1, names the file and the reason, and leaves the
                files that were there (given with --existing, overwritten by --force) byte for
                byte, with no partial files beside them
  gamma-sweep   sceto-gamma-sweep --quiet exits with 0 and prints nothing, and writes
                gamma_sweep.csv (gamma 0.1, 0.2, ..., 1.0, every plan converged and certified with a
                clearance of at least -1e-6) and its two figures (well formed XML)
  interrupt     SIGINT (or --signal TERM) once the program's first line, matching --ready (on
                stdout, or with --ready-on-stderr its first progress line), is out stops the run
                within --stops-within seconds, far less than it would take: it ends by that
                signal, with one message matching --expect on stderr, and nothing written: the
                directories the run made for --out (two levels, new) are gone, or the files
                there (--existing) are left byte for byte
  no-overwrite  a second run into the same directory without --force exits with 2 and leaves
                the first run's files byte for byte; with --force it writes them again
  appear        a file that appears in --out once the run is under way (--appear NAME, after
                the first line on stdout matches --ready) is kept byte for byte, and nothing else
                is written: exit 1, with a message matching --expect on stderr
  quickstart    scripts/quickstart.sh (given as --program) builds sceto-plan for the paper's
                model into its own directory and plans the default lab; run again into the
                same directory it refuses and leaves the files as they were; the program refuses
                other models (the scenario after --) with exit 2 and a message matching --expect
  monte-carlo   the study writes results.csv (a row per trial and method, both methods on the
                same pair), summary.json (counts that agree with the rows), table.md and
                flights.svg (well formed XML), and every SC-ETO plan converged and is certified
                (second-order solver); summary.json records the options the study was given

Each check works in its own fresh directory, --work-dir, passing its out/ subdirectory to the
program as --out. Arguments after -- go to the program; an argument <empty> stands for "".
"""

import argparse
import csv
import hashlib
import json
import math
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ElementTree

PLAN_FILES = ("plan.csv", "summary.json", "plan.svg", "convergence.csv")


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def run(program, arguments, out_dir, preexec_fn=None):
    command = [program] + arguments + ["--out", out_dir]
    print("running: " + " ".join(repr(word) if not word else word for word in command))
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=preexec_fn)
    print("exit code: %d" % result.returncode)
    print("stdout:\n" + result.stdout)
    print("stderr:\n" + result.stderr)
    return result


def fresh_directory(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    return os.path.join(path, "out")


def checksums(directory):
    sums = {}
    for name in sorted(os.listdir(directory)):
        path = os.path.join(directory, name)
        if os.path.islink(path):
            sums[name] = "link to " + os.readlink(path)
            continue
        with open(path, "rb") as file:
            sums[name] = hashlib.sha256(file.read()).hexdigest()
    return sums


def check_convergence(out_dir, summary):
    """convergence.csv: a row at each attempt's start and after every step, in order, ending at
    the point the summary reports."""
    with open(os.path.join(out_dir, "convergence.csv"), newline="") as file:
        rows = list(csv.DictReader(file))
    expected = summary["iterations"] + summary["restarts"] + 1
    if len(rows) != expected:
        fail("convergence.csv has %d rows, expected %d (steps and attempts)" % (len(rows), expected))
    for index, row in enumerate(rows):
        step, attempt = int(row["step"]), int(row["attempt"])
        if index == 0:
            if step != 0 or attempt != 0:
                fail("convergence.csv: the first row is not the start: %s" % row)
            continue
        before = rows[index - 1]
        next_step = attempt == int(before["attempt"]) and step == int(before["step"]) + 1
        next_attempt = attempt == int(before["attempt"]) + 1 and step == int(before["step"])
        if not (next_step or next_attempt) or float(row["elapsed_ms"]) < float(before["elapsed_ms"]):
            fail("convergence.csv: row %d %s does not follow row %d %s" % (index, row, index - 1, before))
    last = rows[-1]
    if int(last["step"]) != summary["iterations"] or int(last["attempt"]) != summary["restarts"]:
        fail("convergence.csv: the last row %s is not the summary's last step" % last)
    # The violation and objective belong to the point; the stationarity also to the multipliers,
    # which a converged solve leaves as they were at its last step when that step was in the
    # last outer iteration. A non-finite value is null in the summary and skipped.
    keys = ["max_violation", "objective"]
    if summary["converged"] and summary["restarts"] == 0 and int(last["outer"]) == summary["outer_iterations"]:
        keys.append("stationarity")
    for key in keys:
        if summary[key] is not None and float(last[key]) != summary[key]:
            fail("convergence.csv: the last %s %s differs from the summary's %r" % (key, last[key], summary[key]))
    if not float(last["elapsed_ms"]) <= summary["solve_ms"]:
        fail("convergence.csv: the last row's time %s exceeds the solve's %r ms" % (last["elapsed_ms"], summary["solve_ms"]))


def check_plan_files(out_dir, rows, expect_exit):
    for name in PLAN_FILES:
        if not os.path.isfile(os.path.join(out_dir, name)):
            fail("%s was not written" % name)

    with open(os.path.join(out_dir, "summary.json")) as file:
        summary = json.load(file)
    for key in ("status", "reason", "converged", "certified", "iterations", "restarts", "solve_ms", "ergodic_metric",
                "objective", "max_violation", "stationarity", "complementarity", "objective_scale", "min_barrier", "min_dcbf_margin", "min_segment", "failures"):
        if key not in summary:
            fail("summary.json has no '%s'" % key)
    good = summary["converged"] and summary["certified"]
    if good != (expect_exit == 0):
        fail("summary.json says converged=%s certified=%s, but the expected exit code is %d"
             % (summary["converged"], summary["certified"], expect_exit))
    if summary["converged"] != (summary["status"] == "converged"):
        fail("summary.json: status '%s' disagrees with converged" % summary["status"])
    if summary["certified"] != (len(summary["failures"]) == 0):
        fail("summary.json: certified disagrees with the list of failures")
    if not summary["objective_scale"] >= 1.0:
        fail("summary.json: objective_scale %r is below 1" % summary["objective_scale"])
    if summary["converged"] and not summary["complementarity"] <= 1e-5 * summary["objective_scale"]:
        fail("summary.json: converged with complementarity %r above the default tolerance 1e-5 times objective_scale %r"
             % (summary["complementarity"], summary["objective_scale"]))
    if not summary["ergodic_metric"] > 0.0:
        fail("summary.json: ergodic_metric %r is not positive" % summary["ergodic_metric"])
    with open(os.path.join(out_dir, "summary.json")) as file:
        text = file.read()
    written = re.search(r'"ergodic_metric": ([^,\n]+)', text).group(1)
    if written != "%.17g" % float(written):
        fail("summary.json: ergodic_metric %s is not written with 17 significant digits (%%.17g)" % written)

    with open(os.path.join(out_dir, "plan.csv"), newline="") as file:
        table = list(csv.reader(file))
    header, body = table[0], table[1:]
    if header[:4] != ["step", "t", "x", "y"] or header[-2:] != ["ux", "uy"]:
        fail("plan.csv: unexpected header %s" % header)
    if len(body) != rows:
        fail("plan.csv has %d rows, expected %d" % (len(body), rows))
    for index, row in enumerate(body):
        if len(row) != len(header) or int(row[0]) != index:
            fail("plan.csv: malformed row %d: %s" % (index, row))
        controls = row[-2:]
        if index + 1 < rows and not all(controls):
            fail("plan.csv: row %d has no control" % index)
    if any(body[-1][-2:]):
        fail("plan.csv: the last sample should have empty control fields")

    check_convergence(out_dir, summary)

    root = ElementTree.parse(os.path.join(out_dir, "plan.svg")).getroot()
    if root.tag != "{http://www.w3.org/2000/svg}svg":
        fail("plan.svg: the root element is %s" % root.tag)
    texts = " ".join(element.text or "" for element in root.iter("{http://www.w3.org/2000/svg}text"))
    verdict = "certified" if summary["certified"] else "NOT certified"
    if verdict not in texts or (not summary["converged"] and "not converged" not in texts):
        fail("plan.svg does not state the verdict '%s'" % verdict)


def command_plan(options):
    out_dir = fresh_directory(options.work_dir)
    result = run(options.program, options.arguments, out_dir)
    if result.returncode != options.expect_exit:
        fail("exit code %d, expected %d" % (result.returncode, options.expect_exit))
    check_plan_files(out_dir, options.rows, options.expect_exit)
    with open(os.path.join(out_dir, "summary.json")) as file:
        summary = json.load(file)
    # The printed verdict quotes the smallest h along a segment only where there are obstacles.
    if summary["certified"]:
        line = "certified (no obstacles)" if summary["min_segment"] is None else "certified (smallest h along a segment"
        if line not in result.stdout:
            fail("the printed summary does not say '%s'" % line)
    if options.expect_status:
        with open(os.path.join(out_dir, "summary.json")) as file:
            status = json.load(file)["status"]
        if status != options.expect_status:
            fail("summary.json: status '%s', expected '%s'" % (status, options.expect_status))
    if options.within or options.leaves:
        lower_x, lower_y, upper_x, upper_y = options.within or options.leaves
        with open(os.path.join(out_dir, "plan.csv"), newline="") as file:
            samples = [(float(row["x"]), float(row["y"])) for row in csv.DictReader(file)]
        excess = max(max(lower_x - x, x - upper_x, lower_y - y, y - upper_y) for x, y in samples)
        # The solver's feasibility tolerance, 1e-6, applies to positions scaled to the unit box.
        tolerance = 1e-6 * max(upper_x - lower_x, upper_y - lower_y)
        if options.within and excess > tolerance:
            fail("plan.csv: a sample lies %.3g m outside the workspace" % excess)
        if options.leaves and excess <= tolerance:
            fail("plan.csv: every sample lies inside the workspace, expected the plan to leave it")
        # summary.json and the printed summary report the farthest excursion, by its distance to the box.
        distances = [math.hypot(max(lower_x - x, x - upper_x, 0.0), max(lower_y - y, y - upper_y, 0.0))
                     for x, y in samples]
        farthest = max(distances)
        with open(os.path.join(out_dir, "summary.json")) as file:
            reported = json.load(file)["max_workspace_excursion"]
        if farthest == 0.0:
            if reported is not None:
                fail("summary.json: max_workspace_excursion %r, but every sample lies inside" % reported)
        elif reported is None or reported["step"] != distances.index(farthest) or \
                not math.isclose(reported["distance"], farthest, rel_tol=1e-12):
            fail("summary.json: max_workspace_excursion %r, expected %.17g at step %d"
                 % (reported, farthest, distances.index(farthest)))
        printed = "workspace       left by up to" in result.stdout
        if printed != (farthest > tolerance):
            fail("the printed summary %s the excursion of %.3g m" % ("reports" if printed else "omits", farthest))


def pair_distances(paths):
    """The least centre distance of every pair over the samples and, exactly, along the
    segments both robots fly at once: their offset moves linearly along a segment."""
    closest = {}
    robots = sorted(paths)
    for i, a in enumerate(robots):
        for b in robots[i + 1:]:
            pa, pb = paths[a], paths[b]
            best = math.inf
            for t in range(len(pa) - 1):
                d0 = (pa[t][0] - pb[t][0], pa[t][1] - pb[t][1])
                d1 = (pa[t + 1][0] - pb[t + 1][0], pa[t + 1][1] - pb[t + 1][1])
                change = (d1[0] - d0[0], d1[1] - d0[1])
                squared = change[0] ** 2 + change[1] ** 2
                s = min(1.0, max(0.0, -(d0[0] * change[0] + d0[1] * change[1]) / squared)) if squared > 0 else 0.0
                best = min(best, math.hypot(d0[0] + s * change[0], d0[1] + s * change[1]),
                           math.hypot(*d0), math.hypot(*d1))
            closest[(a, b)] = best
    return closest


def command_team_plan(options):
    out_dir = fresh_directory(options.work_dir)
    result = run(options.program, options.arguments, out_dir)
    if result.returncode != 0:
        fail("exit code %d, expected 0" % result.returncode)
    with open(os.path.join(out_dir, "summary.json")) as file:
        summary = json.load(file)
    if not (summary["converged"] and summary["certified"]):
        fail("the team's plan is not converged and certified: %s" % summary["failures"])
    if summary["robots"] != options.robots or len(summary["per_robot"]) != options.robots:
        fail("summary.json: robots %s, per_robot %d entries, expected %d"
             % (summary["robots"], len(summary["per_robot"]), options.robots))
    separation = summary["separation"]

    with open(os.path.join(out_dir, "plan.csv"), newline="") as file:
        table = list(csv.reader(file))
    header, body = table[0], table[1:]
    if header != ["robot", "step", "t", "x", "y", "ux", "uy"]:
        fail("plan.csv: unexpected header %s" % header)
    if len(body) != options.robots * options.rows:
        fail("plan.csv has %d rows, expected %d robots of %d" % (len(body), options.robots, options.rows))
    paths = {}
    for index, row in enumerate(body):
        robot, step = int(row[0]), int(row[1])
        if robot != index // options.rows or step != index % options.rows:
            fail("plan.csv: row %d is robot %d step %d, out of order" % (index, robot, step))
        paths.setdefault(robot, []).append((float(row[3]), float(row[4])))

    # Independently of the certificate: every pair at least the separation apart at every
    # sample and along every segment, and the summary's minimum the one found here.
    closest = pair_distances(paths)
    tolerance = 1e-6
    for (a, b), distance in closest.items():
        if distance < separation - tolerance:
            fail("robots %d and %d come %.9g m apart, closer than the separation %g" % (a, b, distance, separation))
    reported = {tuple(entry["robots"]): entry["distance"] for entry in summary["closest_approaches"]}
    if set(reported) != set(closest):
        fail("summary.json: closest_approaches lists the pairs %s, expected %s" % (sorted(reported), sorted(closest)))
    for pair, distance in closest.items():
        if abs(reported[pair] - distance) > 1e-9:
            fail("summary.json: robots %s come %.12g m apart, the plan says %.12g" % (pair, reported[pair], distance))
    if abs(summary["min_separation"]["value"] - min(closest.values())) > 1e-6:
        fail("summary.json: min_separation %.12g, the plan's closest pair %.12g"
             % (summary["min_separation"]["value"], min(closest.values())))

    root = ElementTree.parse(os.path.join(out_dir, "plan.svg")).getroot()
    texts = " ".join(element.text or "" for element in root.iter("{http://www.w3.org/2000/svg}text"))
    for robot in range(options.robots):
        if "robot %d" % robot not in texts:
            fail("plan.svg does not name robot %d in its legend" % robot)
    if "closest approach" not in texts or "certified" not in texts:
        fail("plan.svg does not mark the closest approaches and the verdict")


def existing_files(out_dir, names):
    os.makedirs(out_dir, exist_ok=True)
    for name in names or ():
        with open(os.path.join(out_dir, name), "w") as file:
            file.write("written before the run\n")


def one_message(result, pattern):
    lines = result.stderr.strip().splitlines()
    if len(lines) != 1:
        fail("expected one line on stderr, got %d" % len(lines))
    if not re.search(pattern, lines[0]):
        fail("stderr does not match %r" % pattern)


def command_bad_input(options):
    out_dir = fresh_directory(options.work_dir)
    if options.out_under_file:
        blocker = os.path.join(options.work_dir, "a_file")
        with open(blocker, "w") as file:
            file.write("a regular file\n")
        out_dir = os.path.join(blocker, "out")
    if options.existing:
        existing_files(out_dir, options.existing)
    link_targets = []
    for name in options.existing_link or ():
        os.makedirs(out_dir, exist_ok=True)
        target = os.path.join(options.work_dir, name + ".link_target")
        os.symlink(target, os.path.join(out_dir, name))
        link_targets.append(target)
    arguments = list(options.arguments)
    if options.many_keys:
        # A large document with a key in every one of its many objects: reading it takes time in
        # proportion to its size, where placing every key by reading the text from its start
        # took time in proportion to its square (13 s for 100 000 keys).
        scenario = os.path.join(options.work_dir, "many_keys.json")
        with open(scenario, "w") as file:
            file.write('{"junk": [' + ",".join(['{"a": 1}'] * options.many_keys) + "]}\n")
        arguments += ["--scenario", scenario]
    before = checksums(out_dir) if os.path.isdir(out_dir) else None
    started = time.monotonic()
    result = run(options.program, arguments, out_dir)
    if options.within_seconds and time.monotonic() - started > options.within_seconds:
        fail("the program took %.1f s, more than %g s" % (time.monotonic() - started, options.within_seconds))
    if result.returncode != 2:
        fail("exit code %d, expected 2" % result.returncode)
    one_message(result, options.expect)
    after = checksums(out_dir) if os.path.isdir(out_dir) else None
    if after != before:
        fail("the output directory changed: %s -> %s" % (before, after))
    for target in link_targets:
        if os.path.lexists(target):
            fail("the run wrote through a symbolic link to %s" % target)


def limit_file_size(limit):
    def apply():
        # SIGXFSZ at its default action, which ends the program: the program must cope with it.
        signal.signal(signal.SIGXFSZ, signal.SIG_DFL)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


def command_write_failure(options):
    # Without --existing, out/ and the directory below it do not exist before the run, and the
    # run must not leave them behind.
    out_dir = fresh_directory(options.work_dir)
    if options.existing:
        existing_files(out_dir, options.existing)
    else:
        out_dir = os.path.join(out_dir, "nested")
    before = checksums(out_dir) if os.path.isdir(out_dir) else None
    result = run(options.program, options.arguments, out_dir, preexec_fn=limit_file_size(options.file_size_limit))
    if result.returncode != 1:
        fail("exit code %d, expected 1 (a file could not be written)" % result.returncode)
    if not re.search(options.expect, result.stderr):
        fail("stderr does not match %r" % options.expect)
    if before is None:
        if os.path.lexists(os.path.dirname(out_dir)):
            fail("the run left behind the directories it created for %s" % out_dir)
        return
    after = checksums(out_dir)
    if after != before:
        fail("the output directory changed: %s -> %s" % (before, after))


def command_gamma_sweep(options):
    out_dir = fresh_directory(options.work_dir)
    result = run(options.program, options.arguments, out_dir)
    if result.returncode != 0:
        fail("exit code %d, expected 0" % result.returncode)
    if result.stdout or result.stderr:
        fail("--quiet should print nothing")
    with open(os.path.join(out_dir, "gamma_sweep.csv"), newline="") as file:
        rows = list(csv.DictReader(file))
    gammas = [float(row["gamma"]) for row in rows]
    if gammas != [k / 10.0 for k in range(1, 11)]:
        fail("gamma_sweep.csv holds gamma %s, expected 0.1, 0.2, ..., 1.0" % gammas)
    for row in rows:
        if row["converged"] != "true" or row["certified"] != "true":
            fail("gamma %s: converged %s, certified %s" % (row["gamma"], row["converged"], row["certified"]))
        if not float(row["min_clearance"]) >= -1e-6:
            fail("gamma %s: min_clearance %s, below -1e-6" % (row["gamma"], row["min_clearance"]))
        if not (math.isfinite(float(row["ergodic_metric"])) and float(row["ergodic_metric"]) > 0.0):
            fail("gamma %s: ergodic_metric %s" % (row["gamma"], row["ergodic_metric"]))
    for name in ("gamma_sweep.svg", "gamma_metric.svg"):
        ElementTree.parse(os.path.join(out_dir, name))


def command_interrupt(options):
    made = os.path.join(fresh_directory(options.work_dir), "made")
    out_dir = os.path.join(made, "out") if not options.existing else os.path.join(options.work_dir, "out")
    if options.existing:
        existing_files(out_dir, options.existing)
    before = checksums(out_dir) if options.existing else None
    command = [options.program] + options.arguments + ["--out", out_dir]
    print("running: " + " ".join(command))
    # A program started in the background inherits SIGINT ignored, and rightly keeps it so: the
    # check gives it the default, as a terminal's foreground job has.
    def default_signals():
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               preexec_fn=default_signals)
    ready_stream = process.stderr if options.ready_on_stderr else process.stdout
    first_line = ready_stream.readline()
    print("first line: " + first_line)
    if not re.search(options.ready, first_line):
        process.kill()
        fail("the program's first line does not match %r" % options.ready)
    sent = signal.SIGTERM if options.signal == "TERM" else signal.SIGINT
    process.send_signal(sent)
    signalled = time.monotonic()
    try:
        rest, errors = process.communicate(timeout=options.stops_within)
    except subprocess.TimeoutExpired:
        process.kill()
        fail("the program went on for %g s after the signal" % options.stops_within)
    print("ended %.2f s after the signal, exit code %d" % (time.monotonic() - signalled, process.returncode))
    print("stdout, the rest:\n" + rest)
    print("stderr, the rest:\n" + errors)
    # Ended by the signal itself (a negative return code here), as a shell loop needs to stop.
    if process.returncode != -sent:
        fail("exit code %d, expected the end by signal %d" % (process.returncode, sent))
    lines = errors.strip().splitlines()
    # A progress line on stderr may still come between the first and the signal's effect.
    others = [line for line in lines[:-1] if not (options.ready_on_stderr and re.search(options.ready, line))]
    if not lines or others:
        fail("expected the message alone on stderr, got %d lines" % len(lines))
    if not re.search(options.expect, lines[-1]):
        fail("stderr does not end with a line matching %r" % options.expect)
    if options.existing:
        after = checksums(out_dir)
        if after != before:
            fail("the output directory changed: %s -> %s" % (before, after))
    elif os.path.lexists(made):
        fail("the directories the run made are still there: %s" % made)


def command_appear(options):
    out_dir = os.path.join(fresh_directory(options.work_dir), "out")
    command = [options.program] + options.arguments + ["--out", out_dir]
    print("running: " + " ".join(command))
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first_line = process.stdout.readline()
    print("first line: " + first_line)
    if not re.search(options.ready, first_line):
        process.kill()
        fail("the program's first line does not match %r" % options.ready)
    appeared = os.path.join(out_dir, options.appear)
    with open(appeared, "w") as file:
        file.write("the user's own file\n")
    before = checksums(out_dir)
    rest, errors = process.communicate(timeout=120)
    print("stdout, the rest:\n" + rest)
    print("stderr:\n" + errors)
    if process.returncode != 1:
        fail("exit code %d, expected 1" % process.returncode)
    if not re.search(options.expect, errors):
        fail("stderr does not match %r" % options.expect)
    if checksums(out_dir) != before:
        fail("the output directory changed: %s -> %s" % (before, checksums(out_dir)))


def command_no_overwrite(options):
    out_dir = fresh_directory(options.work_dir)
    first = run(options.program, options.arguments, out_dir)
    if first.returncode not in (0, 3):
        fail("the first run failed with exit code %d" % first.returncode)
    before = checksums(out_dir)
    if sorted(before) != sorted(PLAN_FILES):
        fail("the first run wrote %s" % sorted(before))
    second = run(options.program, options.arguments, out_dir)
    if second.returncode != 2:
        fail("the second run without --force exited with %d, expected 2" % second.returncode)
    if "--force" not in second.stderr or "plan.csv" not in second.stderr:
        fail("the refusal should name the existing files and suggest --force")
    if checksums(out_dir) != before:
        fail("the refused run changed the first run's files")
    for name in PLAN_FILES:
        with open(os.path.join(out_dir, name), "w") as file:
            file.write("stale\n")
    forced = run(options.program, options.arguments + ["--force"], out_dir)
    if forced.returncode != first.returncode:
        fail("the run with --force exited with %d, the first with %d" % (forced.returncode, first.returncode))
    if any(digest == hashlib.sha256(b"stale\n").hexdigest() for digest in checksums(out_dir).values()):
        fail("the run with --force left a stale file")


MONTE_CARLO_FILES = ("results.csv", "summary.json", "table.md", "flights.svg")


def command_quickstart(options):
    out_dir = fresh_directory(options.work_dir)
    build_dir = os.path.join(options.work_dir, "build")
    command = ["bash", options.program, "--out", out_dir]
    print("running: " + " ".join(command))
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=dict(os.environ, SCETO_QUICKSTART_BUILD_DIR=build_dir))
    print(result.stdout)
    if result.returncode != 0:
        fail("the quickstart exited with %d" % result.returncode)
    check_plan_files(out_dir, 200, 0)
    before = checksums(out_dir)
    again = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           env=dict(os.environ, SCETO_QUICKSTART_BUILD_DIR=build_dir))
    if again.returncode != 2 or "--force" not in again.stdout:
        fail("a second quickstart into the same directory: exit code %d, expected 2 and a hint at --force"
             % again.returncode)
    if checksums(out_dir) != before:
        fail("a second quickstart without --force changed the first run's files")
    refused_dir = os.path.join(options.work_dir, "refused")
    refused = run(os.path.join(build_dir, "bin", "sceto-plan"), options.arguments, refused_dir)
    if refused.returncode != 2:
        fail("a model outside the quickstart build: exit code %d, expected 2" % refused.returncode)
    lines = refused.stderr.strip().splitlines()
    if len(lines) != 1 or not re.search(options.expect, lines[0]):
        fail("a model outside the quickstart build: stderr does not match %r" % options.expect)
    if os.path.exists(refused_dir):
        fail("a refused scenario wrote into its output directory")


def command_monte_carlo(options):
    out_dir = fresh_directory(options.work_dir)
    result = run(options.program, options.arguments, out_dir)
    if result.returncode not in (0, 3):
        fail("exit code %d, expected 0 or 3" % result.returncode)
    for name in MONTE_CARLO_FILES:
        if not os.path.isfile(os.path.join(out_dir, name)):
            fail("%s was not written" % name)
    with open(os.path.join(out_dir, "results.csv"), newline="") as file:
        rows = list(csv.DictReader(file))
    if len(rows) != 2 * options.trials:
        fail("results.csv has %d rows, expected %d" % (len(rows), 2 * options.trials))
    with open(os.path.join(out_dir, "summary.json")) as file:
        summary = json.load(file)
    arguments = options.arguments
    asked = {
        "inner": arguments[arguments.index("--inner") + 1] if "--inner" in arguments else "second-order",
        "time_scale": float(arguments[arguments.index("--time-scale") + 1]) if "--time-scale" in arguments else 1.0,
        "workspace_bound": "constraint" if "--workspace-constraint" in arguments else "penalty",
    }
    for key, value in asked.items():
        if summary.get(key) != value:
            fail("summary.json: %s is %r, but the study was asked for %r" % (key, summary.get(key), value))
    for method in ("sc-eto", "eto"):
        mine = [row for row in rows if row["method"] == method]
        counts = summary[method]
        if counts["trials"] != options.trials or len(mine) != options.trials:
            fail("%s: %d trials in summary.json, %d rows" % (method, counts["trials"], len(mine)))
        for key, column in (("converged", "converged"), ("certified", "certified")):
            if counts[key] != sum(row[column] == "true" for row in mine):
                fail("%s: summary.json's %s disagrees with results.csv" % (method, key))
        perfect = sum(float(row["plan_clearance"]) >= 0 and row["plan_leaves_workspace"] == "false" for row in mine)
        exits = sum(row["plan_leaves_workspace"] == "true" for row in mine)
        if any((row["plan_leaves_workspace"] == "true") != (float(row["plan_workspace_excursion"]) > 4.5e-6)
               for row in mine):
            fail("%s: plan_leaves_workspace disagrees with plan_workspace_excursion (the lab's tolerance 1e-6 x 4.5 m)"
                 % method)
        if counts["plan_collision_free"] != perfect or counts["plan_workspace_exits"] != exits:
            fail("%s: summary.json's plan_collision_free or plan_workspace_exits disagrees with results.csv" % method)
        free = sum(row["collision"] == "false" for row in mine)
        if counts["collision_free"] != free or abs(counts["success_rate"] - free / options.trials) > 1e-12:
            fail("%s: summary.json's collision_free or success_rate disagrees with results.csv" % method)
    for trial in range(options.trials):
        pair = [(row["start_x"], row["start_y"], row["goal_x"], row["goal_y"]) for row in rows if int(row["trial"]) == trial]
        if len(pair) != 2 or pair[0] != pair[1]:
            fail("trial %d: the two methods did not plan the same start and goal" % trial)
    for row in rows:
        if (asked["inner"] == "second-order" and row["method"] == "sc-eto"
                and (row["converged"] != "true" or row["certified"] != "true")):
            fail("trial %s: the SC-ETO plan is not converged and certified" % row["trial"])
        if row["collision"] == "true" and not row["collision_with"]:
            fail("trial %s: a collision without what it hit" % row["trial"])
    root = ElementTree.parse(os.path.join(out_dir, "flights.svg")).getroot()
    if root.tag != "{http://www.w3.org/2000/svg}svg":
        fail("flights.svg: the root element is %s" % root.tag)
    with open(os.path.join(out_dir, "table.md")) as file:
        table = file.read()
    if "| SC-ETO | 100 % |" not in table or "| ETO with distance constraints | 38 % |" not in table:
        fail("table.md does not set the paper's rates beside ours")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("check", choices=("plan", "team-plan", "bad-input", "write-failure", "gamma-sweep", "interrupt",
                                          "no-overwrite", "quickstart", "monte-carlo", "appear"))
    parser.add_argument("--program", required=True)
    parser.add_argument("--work-dir", required=True)
    parser.add_argument("--rows", type=int, help="plan, team-plan: samples expected in plan.csv (per robot)")
    parser.add_argument("--robots", type=int, help="team-plan: the robots of the team")
    parser.add_argument("--expect-exit", type=int, default=0, help="plan: the expected exit code")
    parser.add_argument("--expect-status", help="plan: the solver status summary.json must report")
    parser.add_argument("--within", type=float, nargs=4, metavar=("LX", "LY", "UX", "UY"),
                        help="plan: every sample must lie in this box, within 1e-6 of its extent")
    parser.add_argument("--leaves", type=float, nargs=4, metavar=("LX", "LY", "UX", "UY"),
                        help="plan: some sample must lie outside this box by more than 1e-6 of its extent")
    parser.add_argument("--trials", type=int, help="monte-carlo: the number of trials asked for")
    parser.add_argument("--expect", help="bad-input, quickstart, interrupt: a pattern the message must match")
    parser.add_argument("--existing", action="append",
                        help="bad-input, write-failure, interrupt: a file to create in out/ beforehand")
    parser.add_argument("--signal", choices=("INT", "TERM"), default="INT", help="interrupt: the signal to send")
    parser.add_argument("--ready", help="interrupt, appear: a pattern the line after which the signal is sent (the "
                        "file made) must match")
    parser.add_argument("--appear", help="appear: the file made in --out while the run is under way")
    parser.add_argument("--ready-on-stderr", action="store_true", help="interrupt: that line comes on stderr")
    parser.add_argument("--stops-within", type=float, default=20.0,
                        help="interrupt: the longest the program may go on after the signal, in seconds")
    parser.add_argument("--existing-link", action="append", help="bad-input: a symbolic link to nothing to create in out/")
    parser.add_argument("--out-under-file", action="store_true", help="bad-input: --out names a directory inside a file")
    parser.add_argument("--many-keys", type=int, default=0,
                        help="bad-input: plan from a generated scenario with this many objects under an unknown key")
    parser.add_argument("--within-seconds", type=float, default=0.0, help="bad-input: the most the run may take")
    parser.add_argument("--file-size-limit", type=int, default=4096, help="write-failure: the largest file in bytes")
    # argparse cannot take a second positional list after --, so the program's arguments are split off here.
    argv = sys.argv[1:]
    split = argv.index("--") if "--" in argv else len(argv)
    options = parser.parse_args(argv[:split])
    options.arguments = ["" if word == "<empty>" else word for word in argv[split + 1:]]
    commands = {"plan": command_plan, "team-plan": command_team_plan, "bad-input": command_bad_input,
                "write-failure": command_write_failure, "gamma-sweep": command_gamma_sweep, "interrupt": command_interrupt,
                "no-overwrite": command_no_overwrite, "quickstart": command_quickstart, "monte-carlo": command_monte_carlo,
                "appear": command_appear}
    commands[options.check](options)
    print("PASS")


if __name__ == "__main__":
    main()
