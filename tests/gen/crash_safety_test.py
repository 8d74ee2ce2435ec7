#!/usr/bin/env python3
"""Crash safety of `thrustlut generate` (issue 11 §4), run as a user would run it.

Usage: crash_safety_test.py THRUSTLUT LAYOUT.yaml

`generate` is stopped deterministically at a named point with the documented test hook
THRUSTLUT_TEST_STOP_AT (solve: the first X-slice is solved and the workers are running; write: the
first slice is in the temporary table file), then killed with SIGKILL or SIGINT. Every case checks
that the previous outputs are byte-identical, that no worker survives (and how fast they stop),
and that the next run leaves no temporary file. Then: two concurrent runs to one output, stale
temporaries of dead and live processes, and a file size limit (RLIMIT_FSIZE) on the table and on a
header. Waits are generous (the machine is shared); nothing is timed except the reported latency.
"""
import os
import resource
import signal
import subprocess
import sys
import tempfile
import time

EXE, LAYOUT = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
WAIT = 120.0          # s: the longest any step may take on a loaded 2-core machine
STOP_LATENCY = 5.0    # s: SIGINT to the last worker gone; the handler kills them at once
failures = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        failures.append(what)


def default_signals():
    # A test runner may have SIGINT ignored (a background job of a shell): generate keeps an ignored
    # SIGINT, as nohup expects, so give the child the default disposition a terminal user has.
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_DFL)


def run(args, cwd, env=None, preexec=default_signals):
    return subprocess.run([EXE] + args, cwd=cwd, env=env, capture_output=True, text=True, timeout=WAIT,
                          preexec_fn=preexec)


def temporaries(d):
    return sorted(f for f in os.listdir(d) if ".tmp-" in f)


def children(pid):
    out = []
    for p in os.listdir("/proc"):
        if not p.isdigit():
            continue
        try:
            with open(f"/proc/{p}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(p))
    return out


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def read(path):
    with open(path, "rb") as f:
        return f.read()


def plant(d, outputs, old):
    for name in outputs:
        with open(os.path.join(d, name), "wb") as f:
            f.write(old[name])


def valid(d, name="out.h5"):
    r = run(["check", name], d)
    return r.returncode == 0 and "table OK" in r.stdout


def main():
    top = tempfile.mkdtemp(prefix="thrustlut-crash-")
    # The previous outputs: a real table and headers from a small grid.
    ref = os.path.join(top, "ref")
    os.mkdir(ref)
    r = run(["generate", LAYOUT, "-o", "out.h5", "--cpp", "out.hpp", "--grid-points", "9", "-q"], ref)
    check(r.returncode == 0, "the previous outputs are generated: " + r.stderr.strip())
    old = {n: read(os.path.join(ref, n)) for n in ("out.h5", "out.hpp")}

    latencies = []
    for streamed in (True, False):
        outputs = ["out.h5"] if streamed else ["out.h5", "out.hpp"]
        args = ["generate", LAYOUT, "-o", "out.h5", "-q", "--jobs", "2"] + ([] if streamed else ["--cpp", "out.hpp"])
        for point in ("solve", "write"):
            for sig in (signal.SIGKILL, signal.SIGINT):
                name = f"{'-o' if streamed else '-o --cpp'}, {signal.Signals(sig).name} at {point}"
                d = os.path.join(top, f"case-{int(streamed)}-{point}-{sig}")
                os.mkdir(d)
                plant(d, outputs, old)
                env = dict(os.environ, THRUSTLUT_TEST_STOP_AT=point)
                err_path = os.path.join(d, "..", os.path.basename(d) + ".err")
                with open(err_path, "w") as err:
                    p = subprocess.Popen([EXE] + args, cwd=d, env=env, stdout=subprocess.DEVNULL, stderr=err,
                                         preexec_fn=default_signals)
                deadline = time.monotonic() + WAIT
                while "stopped at test point" not in open(err_path).read() and time.monotonic() < deadline:
                    if p.poll() is not None:
                        break
                    time.sleep(0.02)
                check(p.poll() is None, f"{name}: generate stopped at the test point")
                workers = children(p.pid)
                check(len(workers) == 2, f"{name}: 2 workers running when the signal comes ({workers})")
                check(len(temporaries(d)) == 1, f"{name}: the temporary table file exists ({temporaries(d)})")
                t0 = time.monotonic()
                p.send_signal(sig)
                try:
                    p.wait(timeout=WAIT)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
                while any(alive(w) for w in workers) and time.monotonic() - t0 < WAIT:
                    time.sleep(0.005)
                latency = time.monotonic() - t0
                stderr = open(err_path).read()
                check(p.returncode == -sig, f"{name}: ends by the signal (status {p.returncode})")
                check(not any(alive(w) for w in workers), f"{name}: no worker left")
                if sig == signal.SIGINT:
                    latencies.append(latency)
                    check(latency < STOP_LATENCY, f"{name}: workers gone {latency * 1000:.0f} ms after SIGINT")
                    check("interrupted by SIGINT; workers stopped" in stderr, f"{name}: says so: {stderr.strip()!r}")
                    check(temporaries(d) == [], f"{name}: SIGINT removes the temporary file")
                for n in outputs:
                    check(read(os.path.join(d, n)) == old[n], f"{name}: {n} byte-identical to the previous one")
                # The next run removes a killed run's temporary and leaves none of its own.
                r = run([a for a in args if a != "-q"], d)
                check(r.returncode == 0, f"{name}: the next run succeeds: {r.stderr.strip()[-200:]}")
                if sig == signal.SIGKILL:
                    check("removed .out.h5.tmp-" in r.stderr,
                          f"{name}: the next run removes the stale temporary")
                check(temporaries(d) == [], f"{name}: no temporary file after the next run ({temporaries(d)})")
                check(valid(d), f"{name}: the new table passes thrustlut check")

    # Two concurrent runs to one output: each writes its own temporary, the last rename wins.
    d = os.path.join(top, "concurrent")
    os.mkdir(d)
    plant(d, ["out.h5"], old)
    args = [EXE, "generate", LAYOUT, "-o", "out.h5", "-q", "--jobs", "1", "--grid-points", "65"]
    procs = [subprocess.Popen(args, cwd=d, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    overlapped = False
    while any(p.poll() is None for p in procs):
        overlapped = overlapped or len(temporaries(d)) == 2
        time.sleep(0.01)
    results = [(p.returncode, p.stderr.read()) for p in procs]
    check(all(rc == 0 for rc, _ in results), f"concurrent: both runs succeed {results}")
    check(overlapped, "concurrent: both temporaries existed at once (the runs overlapped)")
    check(temporaries(d) == [], "concurrent: no temporary file left")
    check(valid(d), "concurrent: the output is one complete table that passes thrustlut check")

    # Stale temporaries: a dead process's goes, a live process's (a concurrent run) stays.
    d = os.path.join(top, "stale")
    os.mkdir(d)
    dead = subprocess.Popen(["true"])
    dead.wait()
    stale, live = f".out.h5.tmp-{dead.pid}-0", f".out.h5.tmp-{os.getpid()}-0"
    for n in (stale, live, ".other.h5.tmp-1-0"):
        open(os.path.join(d, n), "w").close()
    r = run(["generate", LAYOUT, "-o", "out.h5", "--grid-points", "5"], d)
    check(r.returncode == 0, "stale: generate succeeds")
    left = sorted(os.listdir(d))
    check(stale not in left, f"stale: the temporary of dead pid {dead.pid} is removed")
    check(live in left, "stale: the temporary of a live process is kept")
    check(".other.h5.tmp-1-0" in left, "stale: another output's temporary is not touched")

    # A file size limit: write() fails with EFBIG (SIGXFSZ is ignored), the message names the file.
    fresh = os.path.join(top, "fresh")
    os.mkdir(fresh)
    r = run(["generate", LAYOUT, "-o", "out.h5", "--cpp", "out.hpp", "-q"], fresh)
    h5_size, hpp_size = (os.path.getsize(os.path.join(fresh, n)) for n in ("out.h5", "out.hpp"))
    for limit, what in ((h5_size // 2, "the table"), (h5_size + 4096, "the header")):
        d = os.path.join(top, f"fsize-{limit}")
        os.mkdir(d)
        plant(d, ["out.h5", "out.hpp"], old)

        def limited(limit=limit):
            default_signals()
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

        if what == "the header":
            check(hpp_size > limit, f"RLIMIT_FSIZE: the header ({hpp_size} B) exceeds the limit ({limit} B)")
        r = run(["generate", LAYOUT, "-o", "out.h5", "--cpp", "out.hpp", "-q"], d, preexec=limited)
        name = f"RLIMIT_FSIZE {limit} B ({what} too big)"
        check(r.returncode == 1, f"{name}: exit status 1 ({r.returncode})")
        failed = "out.hpp" if what == "the header" else "out.h5"
        check(failed + ":" in r.stderr and "File too large" in r.stderr, f"{name}: the message: {r.stderr.strip()!r}")
        for n in ("out.h5", "out.hpp"):
            check(read(os.path.join(d, n)) == old[n], f"{name}: {n} unchanged (all outputs or none)")
        check(temporaries(d) == [], f"{name}: no temporary file left")

    if latencies:
        print("SIGINT stop latency (signal to the last worker gone): " +
              ", ".join(f"{x * 1000:.0f} ms" for x in latencies))
    if failures:
        print(f"{len(failures)} check(s) failed (files kept in {top})")
        return 1
    subprocess.run(["rm", "-rf", top])
    print("crash safety: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
