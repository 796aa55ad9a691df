#!/usr/bin/env python3
"""Runs sceto-crazyflie as a user would and checks what it does, without a Crazyflie.

  dry-run     --dry-run writes a stream that --decode lists as the expected flight: the host's
              clear-to-send answer and the two SYSTEM bring-up packets (CPX), 15 take-off hover
              setpoints, the plan's positions in order at --altitude, 5 landing hover setpoints
              sinking, stop, notify-setpoint-stop; a second run without --force exits with 2
              and leaves the file byte for byte, with --force it writes it again
  bad-plan    the program exits with 2, prints one line on stderr matching a pattern, and the
              --dry-run file is not created
  corrupt     a dry-run stream with one byte flipped decodes with an error naming the byte
              offset of the frame and a bad checksum, and exits with 2
  no-device   flying to a device that does not exist exits with 1, naming the device
  refused-before-open
              a plan the program refuses exits with 2 before any device is opened: with a
              --device that does not exist (which would exit with 1 if it were opened), and
              with a pseudo-terminal that offers clear-to-send, on which no byte arrives
  decode-bad-crtp
              a CPX stream with a CRTP frame of 31 payload bytes and a CRTP frame without a
              CRTP header byte decodes with an error for each at its byte offset, goes on with
              the next frame, and exits with 2
  decode-excludes
              every option that only a flight uses is refused beside --decode (exit code 2,
              naming both), where it would be ignored without a word
  dry-run-onto-plan
              --dry-run naming the --plan file is refused with exit code 2, even with --force,
              and the plan is left byte for byte
  dry-run-no-directory
              a --dry-run FILE whose directory does not exist is refused with exit code 2 before
              anything is flown or printed on stdout

The checks below fly to a pseudo-terminal whose other end plays the Crazyflie: it sends its
first clear-to-send once the program has opened the device (the program discards what arrived
before) and announced the flight on stdout, and one after every frame.

  interrupt   Ctrl-C (SIGINT; --signal TERM or HUP for the others that land) during the plan
              lands at once: hover setpoints sinking, stop, notify-setpoint-stop, and the
              program ends by that signal; --presses 2 sends a second one after the first
              landing setpoint, which stops the motors at once if it is Ctrl-C and otherwise
              changes nothing (a closed terminal hangs up twice); --ignored starts the program
              with the signal ignored, which then changes nothing: the whole plan is flown and
              the program exits with 0
  paced       the first clear-to-send comes --delay seconds late, longer than the whole flight
              takes; the setpoints are still spread over the flight's schedule, not sent in a
              burst to catch up
  handshake-interrupt
              no clear-to-send ever comes; Ctrl-C during the wait ends the program at once, by
              SIGINT, and no byte arrives
  handshake-timeout
              no clear-to-send ever comes; the program gives up after the handshake's 3 s with
              exit code 4 and a message (--expect), and no byte arrives
  lost-link   the Crazyflie stops answering after --answer frames; the program exits with 4
              within the clear-to-send timeout, saying where the flight stopped (--expect), and
              sends nothing after the unanswered frame

Each check works in its own fresh directory, --work-dir. Arguments after -- go to the program;
an argument <empty> stands for "".
"""

import argparse
import csv
import hashlib
import os
import re
import select
import shutil
import signal
import struct
import subprocess
import sys
import time
import tty


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def run(program, arguments):
    command = [program] + arguments
    print("running: " + " ".join(command))
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=30)
    print("exit code: %d" % result.returncode)
    print("stdout:\n" + result.stdout)
    print("stderr:\n" + result.stderr)
    return result


def fresh_directory(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)


def as_f32(value):
    return struct.unpack("<f", struct.pack("<f", value))[0]


def plan_positions(path, robot):
    with open(path, newline="") as file:
        rows = list(csv.DictReader(file))
    return [(float(row["x"]), float(row["y"])) for row in rows if int(row.get("robot", "0")) == robot]


def values(line):
    return {key: as_f32(float(value)) for key, value in re.findall(r"(\w+)=(\S+)", line)}


def check_flight_listing(lines, positions, altitude, framing):
    # Each line: offset, then the frame.
    frames = [re.sub(r"^\s*\d+\s+", "", line) for line in lines]
    if any(frame.startswith("error") for frame in frames):
        fail("the dry-run stream has framing errors")
    if framing == "cpx":
        expected_start = ["clear-to-send", "cpx  STM32<-HOST SYSTEM  21 01", "cpx  STM32<-HOST SYSTEM  20 01"]
        for index, prefix in enumerate(expected_start):
            if not frames[index].startswith(prefix):
                fail("frame %d is %r, expected %r" % (index + 1, frames[index], prefix))
        frames = frames[3:]
        crtp_prefix = "cpx  STM32<-HOST CRTP  "
    else:
        crtp_prefix = "syslink  "
    for index, frame in enumerate(frames):
        if not frame.startswith(crtp_prefix):
            fail("frame %r does not carry CRTP in %s framing" % (frame, framing))
    packets = [frame[len(crtp_prefix):] for frame in frames]
    expected_count = 15 + len(positions) + 5 + 2
    if len(packets) != expected_count:
        fail("%d CRTP packets, expected %d" % (len(packets), expected_count))
    for index in range(15):
        if "hover" not in packets[index] or values(packets[index])["z"] != as_f32(altitude):
            fail("take-off setpoint %d is %r" % (index + 1, packets[index]))
    for k, (x, y) in enumerate(positions):
        packet = packets[15 + k]
        v = values(packet)
        if not packet.startswith("port 7 ch 0  position") or (v["x"], v["y"], v["z"], v["yaw"]) != (
                as_f32(x), as_f32(y), as_f32(altitude), 0.0):
            fail("plan sample %d: %r, expected x=%r y=%r z=%r" % (k + 1, packet, x, y, altitude))
    landing = packets[15 + len(positions):15 + len(positions) + 5]
    heights = [values(packet)["z"] for packet in landing]
    if not all("hover" in packet for packet in landing) or heights != sorted(heights, reverse=True) \
            or heights[0] != as_f32(altitude) or not heights[-1] < altitude:
        fail("landing setpoints %r do not sink from the altitude" % landing)
    if packets[-2] != "port 7 ch 0  stop" or not packets[-1].startswith("port 7 ch 1  notify-setpoint-stop"):
        fail("the flight does not end with stop and notify-setpoint-stop: %r" % packets[-2:])


def sha256(path):
    with open(path, "rb") as file:
        return hashlib.sha256(file.read()).hexdigest()


def command_dry_run(options):
    fresh_directory(options.work_dir)
    stream = os.path.join(options.work_dir, "flight.bin")
    result = run(options.program, options.arguments + ["--dry-run", stream])
    if result.returncode != 0:
        fail("exit code %d, expected 0" % result.returncode)
    if not os.path.isfile(stream):
        fail("--dry-run wrote no file")
    decoded = run(options.program, ["--decode", stream])
    if decoded.returncode != 0:
        fail("--decode exited with %d" % decoded.returncode)
    check_flight_listing(decoded.stdout.strip().splitlines(), plan_positions(options.plan, options.robot),
                         options.altitude, options.framing)

    before = sha256(stream)
    again = run(options.program, options.arguments + ["--dry-run", stream])
    if again.returncode != 2 or "--force" not in again.stderr:
        fail("a second dry run without --force should exit with 2 and suggest --force")
    if sha256(stream) != before:
        fail("the refused run changed the file")
    with open(stream, "wb") as file:
        file.write(b"stale")
    forced = run(options.program, options.arguments + ["--dry-run", stream, "--force"])
    if forced.returncode != 0 or sha256(stream) != before:
        fail("the run with --force did not write the same stream again")


def command_bad_plan(options):
    fresh_directory(options.work_dir)
    stream = os.path.join(options.work_dir, "flight.bin")
    result = run(options.program, options.arguments + ["--dry-run", stream])
    if result.returncode != 2:
        fail("exit code %d, expected 2" % result.returncode)
    lines = result.stderr.strip().splitlines()
    if len(lines) != 1:
        fail("expected one line on stderr, got %d" % len(lines))
    if not re.search(options.expect, lines[0]):
        fail("stderr does not match %r" % options.expect)
    if result.stdout:
        fail("a refused plan should print nothing on stdout")
    if os.path.exists(stream):
        fail("the --dry-run file was created")


def command_corrupt(options):
    fresh_directory(options.work_dir)
    stream = os.path.join(options.work_dir, "flight.bin")
    if run(options.program, options.arguments + ["--dry-run", stream]).returncode != 0:
        fail("the dry run failed")
    with open(stream, "rb") as file:
        data = bytearray(file.read())
    # The first take-off setpoint starts after FF 00 and the two 7-byte bring-up frames; flip
    # a byte of its height.
    data[16 + 20] ^= 0x40
    with open(stream, "wb") as file:
        file.write(data)
    decoded = run(options.program, ["--decode", stream])
    if decoded.returncode != 2:
        fail("exit code %d, expected 2" % decoded.returncode)
    if not re.search(r"^\s*16  error: bad checksum", decoded.stdout, re.MULTILINE):
        fail("the listing does not report a bad checksum at byte 16")
    if "1 framing error" not in decoded.stderr:
        fail("stderr does not count the framing error")
    # Every other frame still decodes.
    if decoded.stdout.count("hover") != 14 + 5:
        fail("the frames around the corrupted one should still decode")


def command_no_device(options):
    result = run(options.program, options.arguments + ["--device", "/nonexistent/ttyUSB9"])
    if result.returncode != 1:
        fail("exit code %d, expected 1" % result.returncode)
    if "cannot open /nonexistent/ttyUSB9" not in result.stderr:
        fail("stderr does not name the device")


def command_refused_before_open(options):
    result = run(options.program, options.arguments + ["--device", "/nonexistent/ttyUSB9"])
    if result.returncode != 2:
        fail("exit code %d, expected 2: the plan must be refused before the device is opened" % result.returncode)
    if not re.search(options.expect, result.stderr):
        fail("stderr does not match %r" % options.expect)

    master, slave = open_pty()
    command = [options.program] + options.arguments + ["--device", os.ttyname(slave)]
    print("running: " + " ".join(command))
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    received = b""
    try:
        deadline = time.monotonic() + 10
        while process.poll() is None and time.monotonic() < deadline:
            os.write(master, b"\xff\x00")
            received += drain(master, 0.05)
        stdout, stderr = process.communicate(timeout=10)
        received += drain(master, 0.2)
    finally:
        stop_process(process)
        os.close(master)
        os.close(slave)
    report(process, stdout, stderr)
    if process.returncode != 2:
        fail("exit code %d on a pseudo-terminal, expected 2" % process.returncode)
    if received:
        fail("%d bytes arrived for a refused plan, expected none" % len(received))


def cpx_frame(payload):
    checksum = 0xFF ^ len(payload)
    for byte in payload:
        checksum ^= byte
    return bytes([0xFF, len(payload)]) + bytes(payload) + bytes([checksum])


def command_decode_bad_crtp(options):
    fresh_directory(options.work_dir)
    stream_path = os.path.join(options.work_dir, "bad_crtp.bin")
    oversized = cpx_frame([0x19, 0x03, 0x7C] + [0x00] * 31)  # a CRTP header and 31 payload bytes
    headerless = cpx_frame([0x19, 0x03])                      # function CRTP, nothing after it
    stop = cpx_frame([0x19, 0x03, 0x7C, 0x00])
    stream = b"\xff\x00" + oversized + headerless + stop
    with open(stream_path, "wb") as file:
        file.write(stream)
    decoded = run(options.program, ["--decode", stream_path])
    if decoded.returncode != 2:
        fail("exit code %d, expected 2" % decoded.returncode)
    expected = [
        "%6d  clear-to-send" % 0,
        "%6d  error: CRTP payload of 31 bytes exceeds the limit of 30" % 2,
        "%6d  error: CRTP frame without a CRTP header byte" % (2 + len(oversized)),
        "%6d  cpx  STM32<-HOST CRTP  port 7 ch 0  stop" % (2 + len(oversized) + len(headerless)),
    ]
    if decoded.stdout.splitlines() != expected:
        fail("the listing is %r, expected %r" % (decoded.stdout.splitlines(), expected))
    if "2 framing errors in %d bytes" % len(stream) not in decoded.stderr:
        fail("stderr does not count the two errors")


def command_decode_excludes(options):
    fresh_directory(options.work_dir)
    flight_options = [["--device", "/dev/null"], ["--baud", "9600"], ["--altitude", "1"], ["--robot", "1"],
                      ["--geofence", "0,1,0,1"], ["--max-speed", "1"], ["--time-scale", "0.5"]]
    for option in flight_options:
        result = run(options.program, ["--decode", os.path.join(options.work_dir, "stream.bin")] + option)
        if result.returncode != 2:
            fail("--decode with %s: exit code %d, expected 2" % (option[0], result.returncode))
        if not re.search(r"--decode excludes %s|%s excludes --decode" % (option[0], option[0]), result.stderr):
            fail("--decode with %s: stderr %r does not name both" % (option[0], result.stderr))


def command_dry_run_onto_plan(options):
    fresh_directory(options.work_dir)
    plan = os.path.join(options.work_dir, "plan.csv")
    shutil.copyfile(options.plan, plan)
    with open(plan, "rb") as file:
        before = file.read()
    for target in (plan, os.path.join(options.work_dir, ".", "plan.csv")):
        result = run(options.program, ["--plan", plan, "--dry-run", target, "--force"])
        if result.returncode != 2:
            fail("--dry-run %s: exit code %d, expected 2" % (target, result.returncode))
        if "is the --plan file" not in result.stderr:
            fail("stderr %r does not say the --dry-run file is the plan" % result.stderr)
    with open(plan, "rb") as file:
        if file.read() != before:
            fail("the plan was changed")


def command_dry_run_no_directory(options):
    fresh_directory(options.work_dir)
    stream = os.path.join(options.work_dir, "missing", "flight.bin")
    result = run(options.program, ["--plan", options.plan, "--dry-run", stream])
    if result.returncode != 2:
        fail("exit code %d, expected 2" % result.returncode)
    if "is in no directory" not in result.stderr:
        fail("stderr %r does not name the missing directory" % result.stderr)
    if result.stdout:
        fail("a refused dry run should print nothing on stdout, got %r" % result.stdout)
    if os.path.exists(os.path.dirname(stream)):
        fail("the directory was created")


def open_pty():
    master, slave = os.openpty()
    tty.setraw(slave)
    return master, slave


def drain(master, seconds):
    """What arrives on the master end within seconds."""
    data = b""
    deadline = time.monotonic() + seconds
    while True:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return data
        ready, _, _ = select.select([master], [], [], remaining)
        if not ready:
            return data
        try:
            chunk = os.read(master, 4096)
        except OSError:
            return data
        if not chunk:
            return data
        data += chunk


def stop_process(process):
    if process.poll() is None:
        process.kill()
        process.wait()


def report(process, stdout, stderr):
    print("exit code: %d\nstdout:\n%s\nstderr:\n%s" % (process.returncode, stdout.decode(errors="replace"),
                                                     stderr.decode(errors="replace")))


def start_on_pty(options):
    """Starts the program on a fresh pseudo-terminal; returns once it has opened the device and
    said so on stdout, with (master, slave, process, the first stdout line)."""
    master, slave = open_pty()
    command = [options.program] + options.arguments + ["--device", os.ttyname(slave)]
    print("running: " + " ".join(command))
    # A program started in the background inherits SIGINT ignored, and keeps what it inherits
    # ignored: the check gives it the defaults a terminal's foreground job has, but for the
    # signal a check asks to be ignored.
    def start_signals():
        for number in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(number, signal.SIG_IGN if number == ignored_signal else signal.SIG_DFL)
    ignored_signal = stop_signal(options) if getattr(options, "ignored", False) else None
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=start_signals)
    first = b""
    deadline = time.monotonic() + 10
    while b"\n" not in first and time.monotonic() < deadline and process.poll() is None:
        ready, _, _ = select.select([process.stdout], [], [], 0.1)
        if ready:
            chunk = os.read(process.stdout.fileno(), 4096)
            if not chunk:
                break
            first += chunk
    if b"\n" not in first:
        stop_process(process)
        os.close(master)
        os.close(slave)
        fail("the program did not announce the flight on stdout: %r" % first)
    return master, slave, process, first


def finish(process, master, slave, first):
    """Waits for the program to end; returns (stdout, stderr) as text."""
    try:
        stdout, stderr = process.communicate(timeout=20)
    finally:
        stop_process(process)
        os.close(master)
        os.close(slave)
    stdout = first + stdout
    report(process, stdout, stderr)
    return stdout.decode(errors="replace"), stderr.decode(errors="replace")


def read_cpx_frames(master, process, on_frame, seconds, answered=None):
    """Sends clear-to-send, then reads CPX frames (checking each checksum), calling
    on_frame(index, payload) and answering each of the first `answered` (all by default) with
    FF 00, until notify-setpoint-stop arrives, the program has ended and sent everything, or
    the time is up."""
    os.write(master, b"\xff\x00")
    buffer = b""
    index = 0
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        ready, _, _ = select.select([master], [], [], 0.1)
        if not ready:
            if process.poll() is not None:
                return
            continue
        try:
            chunk = os.read(master, 256)
        except OSError:
            return  # the program closed the device
        if not chunk:
            return
        buffer += chunk
        while len(buffer) >= 2:
            if buffer[0] != 0xFF:
                fail("byte 0x%02x outside a frame" % buffer[0])
            length = buffer[1]
            if length == 0:
                buffer = buffer[2:]  # the host's clear-to-send answer
                continue
            if len(buffer) < length + 3:
                break
            payload, checksum = buffer[2:2 + length], buffer[2 + length]
            expected = 0xFF ^ length
            for byte in payload:
                expected ^= byte
            if checksum != expected:
                fail("frame %d: bad checksum" % (index + 1))
            buffer = buffer[length + 3:]
            on_frame(index, payload)
            index += 1
            if answered is None or index <= answered:
                os.write(master, b"\xff\x00")
            if payload[2:4] == b"\x7d\x00":
                return


def stop_signal(options):
    return {"INT": signal.SIGINT, "TERM": signal.SIGTERM, "HUP": signal.SIGHUP}[options.signal]


def expect_end_by(process, number):
    """The program ended by signal number itself (Popen's returncode is then -number)."""
    if process.returncode != -number:
        fail("exit status %d, expected the end by %s (%d)" % (process.returncode, signal.Signals(number).name, -number))


def command_interrupt(options):
    master, slave, process, first = start_on_pty(options)
    number = stop_signal(options)
    packets = []
    # Two SYSTEM frames, 15 take-off setpoints, then the signal after the second plan sample.
    press_at = [2 + 15 + 2]

    def on_frame(index, payload):
        packets.append(bytes(payload[2:]))  # the CRTP header and payload, after the CPX header
        if index + 1 == press_at[0]:
            process.send_signal(number)
            if options.presses == 2:
                press_at[0] = -1
        elif options.presses == 2 and press_at[0] == -1 and payload[3:4] == b"\x0a" and payload[2] == 0x7C \
                and len(packets) > 2 + 15 + 2:
            process.send_signal(number)
            press_at[0] = -2

    try:
        read_cpx_frames(master, process, on_frame, 20)
    finally:
        stdout, _ = finish(process, master, slave, first)
    crtp = packets[2:]
    kinds = ["stop" if p == b"\x7c\x00" else "notify" if p[:2] == b"\x7d\x00" else
             "position" if p[:2] == b"\x7c\x07" else "hover" if p[:2] == b"\x7c\x0a" else "other" for p in crtp]
    print("received: " + " ".join(kinds))
    positions = kinds.count("position")
    if options.ignored:
        if process.returncode != 0:
            fail("exit code %d with %s ignored, expected 0" % (process.returncode, signal.Signals(number).name))
        expected = ["hover"] * 15 + ["position"] * options.plan_samples + ["hover"] * 5 + ["stop", "notify"]
        if kinds != expected:
            fail("with %s ignored, expected the whole flight: %s" % (signal.Signals(number).name, " ".join(expected)))
        return
    expect_end_by(process, number)
    cause = {"INT": "Ctrl-C", "TERM": "SIGTERM", "HUP": "a hang-up"}[options.signal]
    # Only a second Ctrl-C stops the motors; a repeated SIGTERM or hang-up still lands.
    stops = options.presses == 2 and number == signal.SIGINT
    said = ("motors stopped on a second Ctrl-C after " if stops else "landed early on ") + cause
    if said not in stdout:
        fail("stdout does not say '%s'" % said)
    if not 2 <= positions < options.plan_samples:
        fail("%d position setpoints: Ctrl-C after the second should have ended the plan early" % positions)
    after = kinds[15 + positions:]
    landing = len(after) - 2
    # The second Ctrl-C goes out when the first landing setpoint arrives; the program sees it
    # before the next setpoint unless this script was slow to send it.
    expected_landing = range(1, 5) if stops else [5]
    if landing not in expected_landing or after != ["hover"] * landing + ["stop", "notify"]:
        fail("after Ctrl-C: %s, expected %s landing hover setpoints, stop, notify" % (after, list(expected_landing)))
    heights = [struct.unpack("<f", p[14:18])[0] for p in crtp[15 + positions:15 + positions + landing]]
    if heights != sorted(heights, reverse=True):
        fail("the landing setpoints do not sink: %s" % heights)


def command_paced(options):
    master, slave, process, first = start_on_pty(options)
    arrivals = []
    try:
        time.sleep(options.delay)
        read_cpx_frames(master, process, lambda index, payload: arrivals.append(time.monotonic()), 20)
    finally:
        finish(process, master, slave, first)
    if process.returncode != 0:
        fail("exit code %d, expected 0" % process.returncode)
    setpoints = arrivals[2:]  # after the two SYSTEM frames
    expected_count = 15 + options.plan_samples + 5 + 2
    if len(setpoints) != expected_count:
        fail("%d setpoint frames, expected %d" % (len(setpoints), expected_count))
    # The last landing setpoint is due 15 + plan samples + 4 intervals of 0.1 s, scaled, after
    # the first take-off setpoint; the pacer never wakes early.
    due = (15 + options.plan_samples + 4) * 0.1 * options.time_scale
    span = setpoints[-3] - setpoints[0]
    print("first take-off to last landing setpoint: %.3f s, due %.3f s" % (span, due))
    if span < 0.9 * due:
        fail("the setpoints came in %.3f s, faster than their schedule of %.3f s: a burst after the late "
             "handshake" % (span, due))
    # A late wake-up is made up for by the next few setpoints, so single gaps may be short; the
    # typical one is the schedule's. The upper bound leaves room for a loaded machine.
    gaps = sorted(b - a for a, b in zip(setpoints[:-2], setpoints[1:-2]))
    median_gap = gaps[len(gaps) // 2]
    interval = 0.1 * options.time_scale
    print("median gap between setpoints: %.3f s, scheduled %.3f s" % (median_gap, interval))
    if median_gap < 0.5 * interval:
        fail("the median gap between setpoints is %.3f s, under half the scheduled %.3f s: a burst"
             % (median_gap, interval))
    if span > due + 2.0:
        fail("the setpoints took %.3f s, far longer than their schedule of %.3f s" % (span, due))


def command_handshake_interrupt(options):
    master, slave, process, first = start_on_pty(options)
    pressed = time.monotonic()
    try:
        # The program counts Ctrl-C from before its announcement, so the press is seen whenever
        # it lands; the pause only lets it land inside the wait for clear-to-send.
        time.sleep(0.2)
        process.send_signal(signal.SIGINT)
        pressed = time.monotonic()
        process.wait(timeout=20)
        ended = time.monotonic()
        received = drain(master, 0.2)
    finally:
        stdout, _ = finish(process, master, slave, first)
    expect_end_by(process, signal.SIGINT)
    print("ended %.3f s after Ctrl-C" % (ended - pressed))
    if ended - pressed > 1.5:
        fail("the program took %.3f s after Ctrl-C to end; the handshake wait should end at once" % (ended - pressed))
    if received:
        fail("%d bytes arrived, expected none before the Crazyflie's clear-to-send" % len(received))
    if "not started" not in stdout:
        fail("stdout does not say the flight did not start")


def command_handshake_timeout(options):
    master, slave, process, first = start_on_pty(options)
    opened = time.monotonic()
    try:
        process.wait(timeout=20)
        ended = time.monotonic()
        received = drain(master, 0.2)
    finally:
        _, stderr = finish(process, master, slave, first)
    if process.returncode != 4:
        fail("exit code %d, expected 4" % process.returncode)
    if ended - opened < 2.5:
        fail("the program gave up after %.3f s, before the handshake's 3 s" % (ended - opened))
    if received:
        fail("%d bytes arrived, expected none without the Crazyflie's clear-to-send" % len(received))
    if not re.search(options.expect, stderr):
        fail("stderr does not match %r" % options.expect)


def command_lost_link(options):
    master, slave, process, first = start_on_pty(options)
    frames = []
    try:
        read_cpx_frames(master, process, lambda index, payload: frames.append(payload), 20, answered=options.answer)
        frames_after = drain(master, 0.3)
    finally:
        _, stderr = finish(process, master, slave, first)
    if process.returncode != 4:
        fail("exit code %d, expected 4" % process.returncode)
    if len(frames) != options.answer + 1:
        fail("%d frames arrived, expected %d: the answered ones and one more" % (len(frames), options.answer + 1))
    if frames_after.replace(b"\xff\x00", b""):
        fail("bytes arrived after the program stopped: %r" % frames_after)
    if not re.search(options.expect, stderr):
        fail("stderr does not match %r" % options.expect)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    checks = {
        "dry-run": command_dry_run,
        "bad-plan": command_bad_plan,
        "corrupt": command_corrupt,
        "no-device": command_no_device,
        "refused-before-open": command_refused_before_open,
        "decode-bad-crtp": command_decode_bad_crtp,
        "decode-excludes": command_decode_excludes,
        "dry-run-onto-plan": command_dry_run_onto_plan,
        "dry-run-no-directory": command_dry_run_no_directory,
        "interrupt": command_interrupt,
        "paced": command_paced,
        "handshake-interrupt": command_handshake_interrupt,
        "handshake-timeout": command_handshake_timeout,
        "lost-link": command_lost_link,
    }
    parser.add_argument("check", choices=sorted(checks))
    parser.add_argument("--program", required=True)
    parser.add_argument("--work-dir", required=True)
    parser.add_argument("--plan", help="dry-run: the plan the arguments fly, to compare positions with; "
                        "dry-run-onto-plan, dry-run-no-directory: the plan to fly")
    parser.add_argument("--robot", type=int, default=0, help="dry-run: the robot the arguments fly")
    parser.add_argument("--altitude", type=float, default=0.4, help="dry-run: the altitude the arguments fly at")
    parser.add_argument("--framing", default="cpx", choices=("cpx", "syslink"))
    parser.add_argument("--expect", help="bad-plan, refused-before-open, handshake-timeout, lost-link: a pattern "
                        "stderr must match")
    parser.add_argument("--presses", type=int, default=1, choices=(1, 2), help="interrupt: signals sent")
    parser.add_argument("--signal", default="INT", choices=("INT", "TERM", "HUP"), help="interrupt: the signal sent")
    parser.add_argument("--ignored", action="store_true", help="interrupt: start the program with --signal ignored")
    parser.add_argument("--plan-samples", type=int, default=4, help="interrupt, paced: samples in the flown plan")
    parser.add_argument("--time-scale", type=float, default=1.0, help="paced: the --time-scale the arguments fly")
    parser.add_argument("--delay", type=float, default=1.5, help="paced: seconds before the first clear-to-send")
    parser.add_argument("--answer", type=int, default=0, help="lost-link: frames the Crazyflie answers")
    argv = sys.argv[1:]
    split = argv.index("--") if "--" in argv else len(argv)
    options = parser.parse_args(argv[:split])
    options.arguments = ["" if word == "<empty>" else word for word in argv[split + 1:]]
    checks[options.check](options)
    print("PASS")


if __name__ == "__main__":
    main()
