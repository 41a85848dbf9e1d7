# The tracking benchmark's per-frame mTRE (mm) of TRACK.csv against poses.csv: the mean distance between a 5x5x5 grid of points over
# +/-100 mm about the isocenter moved by the true and by the found pose (t + Rz Ry Rx about the isocenter).
import csv, math, sys
import numpy as np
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
e = []
for r in rows:
    k = int(r["frame"]); f = [float(r[a]) for a in ("tx","ty","tz","rx","ry","rz")]
    e.append(np.linalg.norm(move(truth[k]) - move(f), axis=1).mean())
    print(k, r["status"], "%.3f" % e[-1], r["seconds"])
print("mTRE median %.3f mean %.3f max %.3f mm; flagged %d" % (np.median(e), np.mean(e), max(e), sum(r["status"] != "ok" for r in rows)))
