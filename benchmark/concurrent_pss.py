"""Runs N copies of a command at once and reports the largest sum of their proportional set sizes.

usage: concurrent_pss.py N COMMAND... ('{k}' in an argument becomes the copy's number, 0 to N - 1)

Every 5 ms it reads Pss from /proc/PID/smaps_rollup of each copy still running and sums them: pages shared
through the page cache (a memory-mapped slab) count once over the copies, private copies N times.
"""
import subprocess
import sys
import time


def pss_kib(pid):
    try:
        with open(f"/proc/{pid}/smaps_rollup") as f:
            for line in f:
                if line.startswith("Pss:"):
                    return int(line.split()[1])
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        pass
    return 0


def main():
    n = int(sys.argv[1])
    command = sys.argv[2:]
    start = time.monotonic()
    copies = [
        subprocess.Popen([a.replace("{k}", str(k)) for a in command], stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        for k in range(n)
    ]
    peak, peak_each, at = 0, [], 0.0
    while any(p.poll() is None for p in copies):
        each = [pss_kib(p.pid) if p.poll() is None else 0 for p in copies]
        if sum(each) > peak:
            peak, peak_each, at = sum(each), each, time.monotonic() - start
        time.sleep(0.005)
    wall = time.monotonic() - start
    outputs = [p.communicate()[0].decode(errors="replace").strip().splitlines() for p in copies]
    failed = [k for k, p in enumerate(copies) if p.returncode != 0]
    for k, lines in enumerate(outputs):
        print(f"copy {k}: {lines[-1] if lines else ''}")
    print(f"{n} copies at once: peak summed PSS {peak / 1024:.0f} MiB at {at:.2f} s "
          f"(each {', '.join(f'{v / 1024:.0f}' for v in peak_each)} MiB); all done in {wall:.2f} s")
    if failed:
        sys.exit(f"copies {failed} failed")


if __name__ == "__main__":
    main()
