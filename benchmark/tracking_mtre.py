# The tracking benchmark's per-frame mTRE (mm) of TRACK.csv against poses.csv: the mean distance between a 5x5x5 grid
# of points over +/-100 mm about the isocenter moved by the true and by the found pose (t + Rz Ry Rx about the
# isocenter). The sudden shift is the first frame whose true translation jumps more than 2 mm from the frame before;
# the frames to recover are those from it to the first frame within RECOVERED_MM (0: found in the shift's own frame;
# its status named where it is not ok). Given `lfdrr track`'s printed output and a label, also the Markdown row of the table.
# Usage: tracking_mtre.py POSES.csv TRACK.csv [TRACK_OUTPUT LABEL]
import csv, math, re, sys
import numpy as np
RECOVERED_MM = 0.5
def R(rx, ry, rz):
    a, b, c = (math.radians(v) for v in (rx, ry, rz))
    X = np.array([[1,0,0],[0,math.cos(a),-math.sin(a)],[0,math.sin(a),math.cos(a)]])
    Y = np.array([[math.cos(b),0,math.sin(b)],[0,1,0],[-math.sin(b),0,math.cos(b)]])
    Z = np.array([[math.cos(c),-math.sin(c),0],[math.sin(c),math.cos(c),0],[0,0,1]])
    return Z @ Y @ X
g = np.linspace(-100, 100, 5)
P = np.array([[x, y, z] for x in g for y in g for z in g])
def move(p): return P @ R(*p[3:]).T + np.array(p[:3])
truth = [list(map(float, l.split(","))) for l in open(sys.argv[1]) if l.strip()]
rows = list(csv.DictReader(open(sys.argv[2])))
e = {}
for r in rows:
    k = int(r["frame"]); f = [float(r[a]) for a in ("tx","ty","tz","rx","ry","rz")]
    e[k] = np.linalg.norm(move(truth[k]) - move(f), axis=1).mean()
    print(k, r["status"], "%.3f" % e[k], r["seconds"])
status = {int(r["frame"]): r["status"] for r in rows}
errors = list(e.values())
flagged = sum(r["status"] != "ok" for r in rows)
print("%d of %d frames tracked; mTRE median %.3f mean %.3f max %.3f mm; flagged %d" % (
    len(rows), len(truth), np.median(errors), np.mean(errors), max(errors), flagged))
shift = next((k for k in range(1, len(truth)) if max(abs(truth[k][a] - truth[k - 1][a]) for a in range(3)) > 2.0), None)
recover = "–"
if shift is not None:
    back = next((k for k in range(shift, len(truth)) if k in e and e[k] <= RECOVERED_MM), None)
    recover = "not within %d frames" % (len(rows) - shift) if back is None else str(back - shift)
    if back is not None and status[back] != "ok":
        recover += " (" + status[back] + ")"
    print("shift at frame %d: frames to recover (mTRE <= %.1f mm): %s" % (shift, RECOVERED_MM, recover))
if len(sys.argv) > 4:
    out = open(sys.argv[3]).read()
    rate = re.search(r"\(([\d.]+) frames/s\)", out)
    lat = re.search(r"median ([\d.]+) ms, 95th percentile ([\d.]+) ms, max ([\d.]+) ms", out)
    drrs = re.search(r"frames/s\), (\d+) DRRs", out)
    cells = [sys.argv[4], "%d/%d" % (len(rows), len(truth)), drrs.group(1) if drrs else "–", rate.group(1) if rate else "–"]
    cells += [lat.group(i) for i in (1, 2, 3)] if lat else ["–"] * 3
    cells += ["%.3f" % np.median(errors), "%.3f" % max(errors), str(flagged), recover]
    print("| " + " | ".join(cells) + " |")
