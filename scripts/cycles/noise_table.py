# Equal-noise comparison of mien and Cycles for scripts/compare-cycles (plain python3, stdlib
# only; pixel arithmetic through oiiotool, which prints per-channel means).
#
#   python3 scripts/cycles/noise_table.py --dir OUT --ref-spp R --spp 4,8,16,32
#
# Reads OUT/mien/sppN/frame.FFFF.exr, OUT/mien/ref/frame.FFFF.exr (ACEScg, converted to linear
# Rec.709 here), OUT/cycles/cycles_sppN.exr, OUT/cycles/cycles_ref.exr, OUT/mien_times.txt and
# OUT/cycles/cycles_times.txt. Noise = relative RMSE over the face pixels (mien reference alpha
# > 0.99): sqrt(mean over pixels and channels of (x - ref)^2) / mean(ref). Each renderer is judged
# against its own reference, rendered with another seed, so the measured MSE is the rung's plus
# the reference's; the latter is taken out assuming variance ~ 1/spp: MSE * R / (R + spp).
# Fits per renderer: log noise = a + b log spp, and seconds = c + d spp (c: BVH build and other
# fixed cost, d: seconds per sample), in wall seconds and in CPU seconds (user + system, all
# threads; steadier than wall time when other jobs share the cores). Prints the table, the time each renderer needs to reach the
# same noise and the speed ratio mien time / Cycles time (< 1: mien is faster).
import math
import os
import re
import subprocess
import sys

ACESCG_TO_REC709_ROWS = "1.70505,-0.13026,-0.02400,-0.62179,1.14080,-0.12897,-0.08326,-0.01055,1.15297"  # oiiotool: row-vector convention, i.e. the transpose


def args():
    a = {}
    it = iter(sys.argv[1:])
    for k in it:
        a[k.lstrip("-").replace("-", "_")] = next(it)
    a["spp"] = [int(s) for s in a["spp"].split(",")]
    a["ref_spp"] = int(a["ref_spp"])
    return a


def oiio_means(cmd):
    out = subprocess.run(["oiiotool"] + cmd + ["--printstats"], check=True, capture_output=True, text=True).stdout
    m = re.findall(r"Stats Avg:\s*([-0-9.e ]+)", out)
    if not m:
        raise SystemExit("noise_table: oiiotool printed no statistics for " + " ".join(cmd))
    return [float(x) for x in m[-1].split()]


def rgb(path, is_mien):
    cmd = ["-i", path, "--ch", "R,G,B"]
    if is_mien:
        cmd += ["--ccmatrix", ACESCG_TO_REC709_ROWS]
    return cmd


def fit_line(xs, ys):
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    if sxx == 0:
        return my, 0.0
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return my - b * mx, b


def read_times(path):
    """{(kind, spp): (wall seconds, CPU seconds)} from lines "kind spp wall [cpu]"."""
    t = {}
    for line in open(path):
        f = line.split()
        t[(f[0], int(f[1]))] = (float(f[2]), float(f[3]) if len(f) > 3 else float("nan"))
    return t


def main():
    a = args()
    d = a["dir"]
    frame = "frame.%04d.exr" % int(a["frame"])
    mask = os.path.join(d, "mask.exr")
    mien_ref = os.path.join(d, "mien", "ref", frame)
    # Face pixels: fully covered in mien's reference (hair off unless asked, so the same geometry).
    subprocess.run(["oiiotool", mien_ref, "--ch", "R=A,G=A,B=A", "--subc", "0.99", "--mulc", "1e6",
                    "--clamp:min=0:max=1", "-d", "float", "-o", mask], check=True)
    m_avg = oiio_means(["-i", mask])[0]
    if m_avg <= 0:
        raise SystemExit("noise_table: the mask is empty (no face pixels?)")
    renderers = {
        "mien": {"ref": mien_ref, "rung": lambda s: os.path.join(d, "mien", "spp%d" % s, frame), "is_mien": True,
                 "times": read_times(os.path.join(d, "mien_times.txt"))},
        "Cycles": {"ref": os.path.join(d, "cycles", "cycles_ref.exr"),
                   "rung": lambda s: os.path.join(d, "cycles", "cycles_spp%d.exr" % s), "is_mien": False,
                   "times": read_times(os.path.join(d, "cycles", "cycles_times.txt"))},
    }
    R = a["ref_spp"]
    print("equal-noise measurement: face pixels %.1f%% of the image; noise = relative RMSE vs the renderer's own %d-spp reference"
          % (100 * m_avg, R))
    print("%-7s %5s %9s %9s %10s %12s" % ("", "spp", "seconds", "CPU s", "rel.RMSE", "RMSE^2*sec"))
    for name, r in renderers.items():
        ref_cmd = rgb(r["ref"], r["is_mien"])
        ref_mean = sum(oiio_means(ref_cmd + ["-i", mask, "--mul"])) / 3 / m_avg
        r["ref_mean"] = ref_mean
        r["rows"] = []
        for s in a["spp"]:
            sq = oiio_means(rgb(r["rung"](s), r["is_mien"]) + ref_cmd + ["--sub", "-i", mask, "--mul", "--dup", "--mul"])
            mse = sum(sq) / 3 / m_avg
            mse *= R / (R + s)  # remove the reference's own variance
            rel = math.sqrt(max(mse, 0.0)) / ref_mean
            sec, cpu = r["times"][("rung", s)]
            r["rows"].append((s, sec, rel, cpu))
            print("%-7s %5d %9.2f %9.2f %10.4f %12.3g" % (name, s, sec, cpu, rel, rel * rel * sec))
        ls = [math.log(row[0]) for row in r["rows"]]
        ln = [math.log(row[2]) for row in r["rows"]]
        r["na"], r["nb"] = fit_line(ls, ln)
        r["tc"], r["td"] = fit_line([row[0] for row in r["rows"]], [row[1] for row in r["rows"]])
        r["tc"] = max(r["tc"], 0.0)
        r["cc"], r["cd"] = fit_line([row[0] for row in r["rows"]], [row[3] for row in r["rows"]])
    print()
    for name, r in renderers.items():
        ref_t = r["times"].get(("ref", R), (float("nan"),) * 2)
        print("%-7s fit: noise ~ spp^%.3f; seconds = %.2f fixed + %.4f per spp; CPU seconds = %.2f + %.4f per spp"
              % (name, r["nb"], r["tc"], r["td"], r["cc"], r["cd"]))
        print("%-7s reference: %d spp in %.1f s (%.1f CPU s), mean %.4f over the face"
              % ("", R, ref_t[0], ref_t[1], r["ref_mean"]))
    m, c = renderers["mien"], renderers["Cycles"]

    def div(a, b):
        return a / b if b > 0 else float("nan")  # a degenerate fit (too few or too noisy rungs)

    def spp_for(r, noise):
        return math.exp((math.log(noise) - r["na"]) / r["nb"])

    print()
    print("time to equal noise, from the fits:      total seconds   |  sampling seconds only  |  sampling CPU seconds")
    print("%8s %6s %6s %7s %7s %6s %7s %7s %6s %7s %7s %6s"
          % ("rel.RMSE", "mien", "Cycles", "mien", "Cycles", "ratio", "mien", "Cycles", "ratio", "mien", "Cycles", "ratio"))
    print("%8s %6s %6s" % ("", "spp", "spp"))
    ratios = []
    for row in m["rows"]:
        noise = row[2]
        sm, sc = spp_for(m, noise), spp_for(c, noise)
        tm, tcyc = m["tc"] + m["td"] * sm, c["tc"] + c["td"] * sc
        um, uc = m["td"] * sm, c["td"] * sc
        vm, vc = m["cd"] * sm, c["cd"] * sc
        ratios.append((div(tm, tcyc), div(um, uc), div(vm, vc)))
        print("%8.4f %6.1f %6.1f %7.2f %7.2f %6.3f %7.2f %7.2f %6.3f %7.1f %7.1f %6.3f"
              % (noise, sm, sc, tm, tcyc, ratios[-1][0], um, uc, ratios[-1][1], vm, vc, ratios[-1][2]))
    k = len(ratios) // 2
    print()
    print("speed ratio at equal noise (rel.RMSE %.4f), mien time / Cycles time, < 1 means mien is faster:"
          % m["rows"][k][2])
    print("  %.3f wall, total (BVH build / sync + sampling)" % ratios[k][0])
    print("  %.3f wall, sampling only" % ratios[k][1])
    print("  %.3f CPU, sampling only (steadiest on a shared machine)" % ratios[k][2])
    summary = "ratio_total %.4f\nratio_sampling %.4f\nratio_sampling_cpu %.4f\n" % ratios[k]
    summary += adaptive_rung(d, frame, mask, m_avg, renderers, R)
    with open(os.path.join(d, "summary.txt"), "w") as f:
        f.write(summary)


def adaptive_rung(d, frame, mask, m_avg, renderers, R):
    """Both renderers adaptive: noise of each threshold's frame (as above, the reference's own
    variance, known from the fixed-spp fit, taken out), log noise fitted against log seconds per
    renderer, and mien's time over Cycles' at equal noise inside both measured ranges."""
    path = os.path.join(d, "adaptive_times.txt")
    if not os.path.exists(path) or os.path.getsize(path) == 0:
        return ""
    rows = {"mien": [], "Cycles": []}
    for line in open(path):
        f = line.split()
        name, i, thr, sec, cpu = f[0], int(f[1]), float(f[2]), float(f[3]), float(f[4])
        r = renderers[name]
        img = os.path.join(d, "mien", "adaptive%d" % i, frame) if name == "mien" else \
            os.path.join(d, "cycles", "cycles_adaptive%d.exr" % i)
        ref_cmd = rgb(r["ref"], r["is_mien"])
        sq = oiio_means(rgb(img, r["is_mien"]) + ref_cmd + ["--sub", "-i", mask, "--mul", "--dup", "--mul"])
        rel2 = sum(sq) / 3 / m_avg / r["ref_mean"] ** 2
        ref_rel = math.exp(r["na"]) * R ** r["nb"]  # the reference's own noise, from the fixed fit
        rel = math.sqrt(max(rel2 - ref_rel ** 2, 1e-12))
        rows[name].append((thr, sec, cpu, rel, f[5] if len(f) > 5 else "-"))
    print()
    print("adaptive rung (each renderer's own adaptive sampling, min 16 spp): noise against time")
    print("%-7s %9s %9s %9s %10s %9s" % ("", "threshold", "seconds", "CPU s", "rel.RMSE", "mean spp"))
    fits = {}
    for name, rr in rows.items():
        for thr, sec, cpu, rel, mean in rr:
            print("%-7s %9.3f %9.2f %9.2f %10.4f %9s" % (name, thr, sec, cpu, rel, mean))
        if len(rr) < 2:
            return ""
        fits[name] = (fit_line([math.log(x[1]) for x in rr], [math.log(x[3]) for x in rr]),
                      fit_line([math.log(x[2]) for x in rr], [math.log(x[3]) for x in rr]))

    def time_for(fit, noise):
        a, b = fit
        return math.exp((math.log(noise) - a) / b) if b < 0 else float("nan")

    # Compared where both renderers were measured: at each rung's noise that lies inside both
    # renderers' measured ranges (each fit interpolates there, neither extrapolates); only if the
    # ranges do not overlap, at mien's middle rung, flagged as an extrapolation.
    lo = max(min(x[3] for x in rr) for rr in rows.values())
    hi = min(max(x[3] for x in rr) for rr in rows.values())
    points = sorted({x[3] for rr in rows.values() for x in rr if lo <= x[3] <= hi})
    extrapolated = not points
    if extrapolated:
        points = [rows["mien"][len(rows["mien"]) // 2][3]]
    for name in rows:
        print("%-7s fit: noise ~ seconds^%.3f (wall), ~ CPU seconds^%.3f" % (name, fits[name][0][1], fits[name][1][1]))
    print()
    print("both adaptive, mien time / Cycles time at equal noise (goal <= 0.25)%s:" %
          (", EXTRAPOLATED: the two renderers' noise ranges do not overlap" if extrapolated else
           ", at each rung inside both renderers' measured noise ranges"))
    print("%10s %8s %8s" % ("rel.RMSE", "wall", "CPU"))
    walls, cpus = [], []
    for noise in points:
        walls.append(time_for(fits["mien"][0], noise) / time_for(fits["Cycles"][0], noise))
        cpus.append(time_for(fits["mien"][1], noise) / time_for(fits["Cycles"][1], noise))
        print("%10.4f %8.3f %8.3f" % (noise, walls[-1], cpus[-1]))
    noise = math.exp(sum(math.log(x) for x in points) / len(points))
    wall = math.exp(sum(math.log(x) for x in walls) / len(walls))
    cpu = math.exp(sum(math.log(x) for x in cpus) / len(cpus))
    if len(points) > 1:
        print("%10s %8.3f %8.3f  (geometric mean)" % ("", wall, cpu))
    return "adaptive_noise %.4f\nadaptive_ratio_total %.4f\nadaptive_ratio_cpu %.4f\n" % (noise, wall, cpu)


main()
