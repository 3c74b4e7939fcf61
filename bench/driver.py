#!/usr/bin/env python3
"""Benchmark driver behind bench/run.sh (standard library only).

Runs the benchmark cases through the `isoremesh remesh` CLI -- the whole process, I/O included --
several times each with 1 and 2 threads, and CGAL 5.5's isotropic remeshing (bench/cgal/cgal_remesh)
on the same inputs at the same vertex count, then prints Markdown tables of medians: wall time and peak
resident memory per process (measured from outside by bench_driver_measure, like /usr/bin/time), the
CLI's per-stage times from its JSON report, and quality measured for both outputs by the same code,
`isoremesh stats OUT --ref IN --json` (average and minimum angle, two-sided Hausdorff distance relative
to the input's bounding-box diagonal). The small cases also run with one thread pinned to each of two
CPUs (--per-core), to show each core's relaxation time beside the two-thread one. Outputs are
deterministic, so quality is measured once per case; the driver checks that every isoremesh output of a
case, with any thread count or pinning, is byte-identical.
"""

import argparse
import hashlib
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

ROOT = Path(__file__).resolve().parent.parent


@dataclass
class Case:
    name: str
    file: str
    vertices: int
    features_deg: Optional[float] = None  # sharp-edge angle for both tools (angle between face normals)
    large: bool = False                   # skipped by --quick


CASES = [
    Case("horse", "horse.ply", 6000),
    Case("fandisk", "fandisk.obj", 4000, features_deg=40.0),
    Case("igea", "igea.off", 10000),
    Case("mannequin", "mannequin.off", 5000),
    Case("nefertiti 1.25M", "nefertiti_x25_1.25M.ply", 416000, large=True),
]

# Canonical order of the CLI's stage names (the JSON report sorts its keys); unknown stages follow.
STAGE_ORDER = ["read", "validate", "pre-process", "resample", "relax", "write", "evaluate"]
THREADS = [1, 2]
RELAX_PHASES = ["setup", "lloyd", "features", "flips", "pins", "snap", "polish", "gaps"]


@dataclass
class Run:
    wall: float
    peak_kib: int
    code: int
    timings: dict = field(default_factory=dict)
    phases: dict = field(default_factory=dict)  # relaxation phases (report's relax.phases_seconds)
    digest: str = ""


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def measure(measurer: Path, command: list, log_path: Path, cpu: Optional[int] = None) -> Run:
    """Runs command under bench_driver_measure, on CPU `cpu` only when given; its stdout and stderr go to
    log_path."""
    result = log_path.with_suffix(".measure")
    pin = (lambda: os.sched_setaffinity(0, {cpu})) if cpu is not None else None
    with open(log_path, "w") as out:
        subprocess.run([str(measurer), str(result), *map(str, command)], stdout=out, stderr=subprocess.STDOUT,
                       check=True, preexec_fn=pin)
    wall, peak, code = result.read_text().split()
    return Run(float(wall), int(peak), int(code))


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def relax_seconds(timings: dict) -> Optional[float]:
    if "relax" in timings:
        return timings["relax"]
    phases = [v for k, v in timings.items() if k.startswith("relax")]
    return sum(phases) if phases else None


def quality(isoremesh: Path, mesh: Path, reference: Path, log_path: Path) -> Optional[dict]:
    with open(log_path, "w") as err:
        p = subprocess.run([str(isoremesh), "stats", str(mesh), "--ref", str(reference), "--json"],
                           stdout=subprocess.PIPE, stderr=err, text=True)
    if p.returncode != 0:
        return None
    j = json.loads(p.stdout)
    return {"vertices": j["mesh"]["vertices"],
            "avg_min_angle": j["mesh"]["avg_min_angle_deg"],
            "min_angle": j["mesh"]["min_angle_deg"],
            "hausdorff": j["distance"]["relative_hausdorff"],
            "same_topology": j.get("same_topology")}


def cgal_calibrate(cgal: Path, case: Case, mesh: Path, work: Path, iterations: int) -> Optional[dict]:
    """Edge length for the case's vertex count, cached in the work folder (CGAL's runs are deterministic)."""
    stat = mesh.stat()
    key = {"input": str(mesh), "size": stat.st_size, "mtime": stat.st_mtime, "vertices": case.vertices,
           "features": case.features_deg, "iterations": iterations, "binary_mtime": cgal.stat().st_mtime}
    cache = work / "cgal_calibration.json"
    if cache.exists():
        j = json.loads(cache.read_text())
        if j.get("key") == key:
            return j
    command = [str(cgal), str(mesh), str(work / "cgal_calibration.ply"), "--vertices", str(case.vertices),
               "--iterations", str(iterations)]
    if case.features_deg is not None:
        command += ["--features", str(case.features_deg)]
    log(f"  CGAL: calibrating the edge length for {case.vertices} vertices")
    p = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        log(f"  CGAL calibration failed: {p.stderr.strip()}")
        return None
    j = json.loads(p.stdout)
    j["key"] = key
    cache.write_text(json.dumps(j, indent=2) + "\n")
    return j


def per_core_cpus(mode: str, case: Case) -> list:
    """The CPUs to pin extra one-thread runs to: the first two this process may use, for the small cases
    (mode "small"), every case ("all") or none ("none"), and none where CPUs cannot be pinned."""
    if mode == "none" or (mode == "small" and case.large) or not hasattr(os, "sched_getaffinity"):
        return []
    cpus = sorted(os.sched_getaffinity(0))
    return cpus[:2] if len(cpus) >= 2 else []


def run_case(case: Case, args, tools: dict, meshes: Path, out: Path) -> dict:
    mesh = meshes / case.file
    entry = {"case": case.name, "file": case.file, "vertices": case.vertices, "features": case.features_deg}
    if not mesh.exists():
        log(f"{case.name}: skipped ({mesh} is absent)")
        entry["skipped"] = "file absent"
        return entry
    work = out / case.name.replace(" ", "_")
    work.mkdir(parents=True, exist_ok=True)
    log(f"{case.name}: {case.file} -> {case.vertices} vertices"
        + (f", features {case.features_deg:g} deg" if case.features_deg is not None else ""))

    calibration = None
    if tools.get("cgal"):
        calibration = cgal_calibrate(tools["cgal"], case, mesh, work, args.cgal_iterations)
        if calibration:
            entry["cgal_calibration"] = {k: calibration[k] for k in ("result", "calibration")}

    # Configurations: (name, threads, CPU or None). The one-thread runs pinned to each CPU show how fast
    # each core is on its own (on a VM the two can differ, and by how much changes over minutes).
    configs = [(f"t{t}", t, None) for t in reversed(THREADS)]
    cpus = per_core_cpus(args.per_core, case)
    configs += [(f"t1_cpu{c}", 1, c) for c in cpus]
    iso_runs = {name: [] for name, _, _ in configs}
    cgal_runs = []
    for r in range(args.runs):
        # Interleaved, so that a noisy spell on the shared machine hits every configuration alike.
        for name, t, cpu in configs:
            output = work / f"isoremesh_{name}.ply"
            report = work / f"isoremesh_{name}.json"
            command = [tools["isoremesh"], "remesh", mesh, output, "-n", case.vertices, "--threads", t, "-q",
                       "--report", report]
            if case.features_deg is not None:
                command += ["--features", case.features_deg]
            run = measure(tools["measure"], command, work / f"isoremesh_{name}.log", cpu)
            if run.code == 0:
                j = json.loads(report.read_text())
                entry["input_vertices"] = j.get("input", {}).get("vertices", "-")
                run.timings = j.get("timings_seconds", {})
                run.phases = j.get("relax", {}).get("phases_seconds", {})
                run.digest = sha256(output)
            iso_runs[name].append(run)
            where = f" on CPU {cpu}" if cpu is not None else ""
            log(f"  run {r + 1}/{args.runs} isoremesh --threads {t}{where}: {run.wall:.2f} s, "
                f"{run.peak_kib / 1024:.1f} MiB" + ("" if run.code == 0 else f", FAILED (exit {run.code})"))
        if calibration:
            length = repr(calibration["result"]["edge_length"])
            command = [tools["cgal"], mesh, work / "cgal.ply", "--edge-length", length,
                       "--iterations", args.cgal_iterations]
            if case.features_deg is not None:
                command += ["--features", case.features_deg]
            run = measure(tools["measure"], command, work / "cgal.log")
            cgal_runs.append(run)
            log(f"  run {r + 1}/{args.runs} CGAL: {run.wall:.2f} s, {run.peak_kib / 1024:.1f} MiB"
                + ("" if run.code == 0 else f", FAILED (exit {run.code})"))

    for name in iso_runs:
        ok = [x for x in iso_runs[name] if x.code == 0]
        entry[f"isoremesh_{name}"] = {
            "runs": len(iso_runs[name]), "failed": len(iso_runs[name]) - len(ok),
            "wall": median(x.wall for x in ok), "peak_kib": median(x.peak_kib for x in ok),
            "relax": median(relax_seconds(x.timings) for x in ok),
            "stages_total": median(x.timings.get("total") for x in ok),
            "stages": {k: median(x.timings.get(k) for x in ok)
                       for k in dict.fromkeys(k for x in ok for k in x.timings) if k != "total"},
            "relax_phases": {k: median(x.phases.get(k) for x in ok)
                             for k in dict.fromkeys(k for x in ok for k in x.phases)},
            "walls": [x.wall for x in iso_runs[name]]}
    entry["pinned_cpus"] = cpus
    digests = {x.digest for runs in iso_runs.values() for x in runs if x.code == 0}
    all_ok = all(x.code == 0 for runs in iso_runs.values() for x in runs)
    entry["identical_outputs"] = all_ok and len(digests) == 1
    final = work / f"isoremesh_t{THREADS[-1]}.ply"
    if iso_runs[f"t{THREADS[-1]}"] and iso_runs[f"t{THREADS[-1]}"][-1].code == 0:
        log("  quality of the isoremesh output (isoremesh stats --ref)")
        entry["isoremesh_quality"] = quality(tools["isoremesh"], final, mesh, work / "stats_isoremesh.log")
    if cgal_runs:
        ok = [x for x in cgal_runs if x.code == 0]
        entry["cgal"] = {"runs": len(cgal_runs), "failed": len(cgal_runs) - len(ok),
                         "wall": median(x.wall for x in ok), "peak_kib": median(x.peak_kib for x in ok),
                         "edge_length": calibration["result"]["edge_length"],
                         "walls": [x.wall for x in cgal_runs]}
        if cgal_runs[-1].code == 0:
            log("  quality of the CGAL output (isoremesh stats --ref)")
            entry["cgal_quality"] = quality(tools["isoremesh"], work / "cgal.ply", mesh, work / "stats_cgal.log")
    return entry


# --- Markdown ----------------------------------------------------------------------------------------

def fmt(value, spec: str, missing: str = "-") -> str:
    return missing if value is None else format(value, spec)


def ratio(a, b, spec: str = ".2f") -> str:
    return "-" if a is None or b is None or b == 0 else format(a / b, spec)


def table(header: list, rows: list, align: list) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(align) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def markdown(entries: list, meta: dict) -> str:
    parts = [f"## isoremesh benchmark ({meta['date']})", "",
             f"Commit `{meta['commit']}`, {meta['cpu']}, {meta['cores']} cores, load average "
             f"{meta['load_before']} before and {meta['load_after']} after; medians of {meta['runs']} runs per "
             f"configuration, interleaved. The machine may be shared: treat differences below ~10 % as noise.", ""]

    header = ["case", "input V", "N", "wall (s)", "peak RSS (MiB)", "Avg∠", "Min∠", "Hausdorff (‰ diag)",
              "relax 1 thr (s)", "relax 2 thr (s)", "speed-up", "identical outputs"]
    rows = []
    for e in entries:
        if "skipped" in e:
            rows.append([e["case"], "-", str(e["vertices"]), f"skipped ({e['skipped']})"] + [""] * (len(header) - 4))
            continue
        t1, t2, q = e["isoremesh_t1"], e["isoremesh_t2"], e.get("isoremesh_quality") or {}
        failed = t1["failed"] + t2["failed"]
        rows.append([e["case"] + (" (features)" if e["features"] is not None else ""),
                     str(e.get("input_vertices", "-")), str(e["vertices"]),
                     fmt(t2["wall"], ".2f") + (f" ({failed} FAILED)" if failed else ""),
                     fmt(t2["peak_kib"] and t2["peak_kib"] / 1024, ".0f"),
                     fmt(q.get("avg_min_angle"), ".2f") + "°" if q else "-",
                     fmt(q.get("min_angle"), ".2f") + "°" if q else "-",
                     fmt(q.get("hausdorff") and 1e3 * q["hausdorff"], ".3f") if q else "-",
                     fmt(t1["relax"], ".2f"), fmt(t2["relax"], ".2f"), ratio(t1["relax"], t2["relax"]) + "×",
                     "yes" if e["identical_outputs"] else "**NO**"])
    parts += ["### isoremesh (`isoremesh remesh IN OUT -n N`, whole process, 2 threads)", "",
              table(header, rows, ["---", "---:", "---:", "---:", "---:", "---:", "---:", "---:", "---:", "---:",
                                   "---:", "---"]), ""]

    stages = list(STAGE_ORDER)
    for e in entries:
        for k in e.get("isoremesh_t2", {}).get("stages", {}):
            if k not in stages:
                stages.append(k)
    rows = []
    for e in entries:
        if "skipped" in e:
            continue
        s = e["isoremesh_t2"]["stages"]
        total = e["isoremesh_t2"]["stages_total"]
        rows.append([e["case"]] + [fmt(s.get(k), ".3f") for k in stages] + [fmt(total, ".3f")])
    if rows:
        parts += ["### isoremesh stages (s, from `--report`, 2 threads; evaluate = topology and angle checks)", "",
                  table(["case"] + stages + ["total"], rows, ["---"] + ["---:"] * (len(stages) + 1)), ""]

    rows = []
    for e in entries:
        if "skipped" in e:
            continue
        p1 = e["isoremesh_t1"].get("relax_phases", {})
        p2 = e["isoremesh_t2"].get("relax_phases", {})
        rows.append([e["case"]] + [f"{fmt(p1.get(k), '.3f')} / {fmt(p2.get(k), '.3f')}" for k in RELAX_PHASES])
    if rows:
        parts += ["### isoremesh relaxation phases (s, 1 thread / 2 threads, from `--report`)", "",
                  table(["case"] + RELAX_PHASES, rows, ["---"] + ["---:"] * len(RELAX_PHASES)), ""]

    rows = []
    for e in entries:
        cpus = e.get("pinned_cpus") or []
        if "skipped" in e or len(cpus) < 2:
            continue
        t2 = e["isoremesh_t2"]["relax"]
        pinned = [e[f"isoremesh_t1_cpu{c}"]["relax"] for c in cpus]
        mean = statistics.mean(pinned) if None not in pinned else None
        rows.append([e["case"], fmt(e["isoremesh_t1"]["relax"], ".3f")] + [fmt(x, ".3f") for x in pinned]
                    + [fmt(t2, ".3f"), ratio(e["isoremesh_t1"]["relax"], t2) + "×"]
                    + [ratio(x, t2) + "×" for x in pinned] + [ratio(mean, t2) + "×"])
    if rows:
        c0, c1 = next(e["pinned_cpus"] for e in entries if len(e.get("pinned_cpus") or []) >= 2)
        parts += ["### Relaxation on each core (s, from `--report`; one thread unpinned, then pinned to one CPU "
                  "with sched_setaffinity; speed-up = 1 thread / 2 threads)", "",
                  table(["case", "1 thr", f"1 thr CPU {c0}", f"1 thr CPU {c1}", "2 thr", "speed-up",
                         f"over CPU {c0}", f"over CPU {c1}", "over their mean"], rows,
                        ["---"] + ["---:"] * 8), ""]

    if meta["cgal_available"]:
        header = ["case", "N reached", "edge length", "wall (s)", "peak RSS (MiB)", "Avg∠", "Min∠",
                  "Hausdorff (‰ diag)", "time ×", "memory ×", "Avg∠ ×", "Min∠ ×", "Hausdorff ×"]
        rows = []
        for e in entries:
            if "skipped" in e:
                rows.append([e["case"], f"skipped ({e['skipped']})"] + [""] * (len(header) - 2))
                continue
            if "cgal" not in e:
                rows.append([e["case"], "CGAL failed"] + [""] * (len(header) - 2))
                continue
            c, cq = e["cgal"], e.get("cgal_quality") or {}
            t2, q = e["isoremesh_t2"], e.get("isoremesh_quality") or {}
            rows.append([e["case"], str(cq.get("vertices", e["cgal_calibration"]["result"]["vertices"])),
                         fmt(c["edge_length"], ".4g"),
                         fmt(c["wall"], ".2f") + (f" ({c['failed']} FAILED)" if c["failed"] else ""),
                         fmt(c["peak_kib"] and c["peak_kib"] / 1024, ".0f"),
                         fmt(cq.get("avg_min_angle"), ".2f") + "°" if cq else "-",
                         fmt(cq.get("min_angle"), ".2f") + "°" if cq else "-",
                         fmt(cq.get("hausdorff") and 1e3 * cq["hausdorff"], ".3f") if cq else "-",
                         ratio(t2["wall"], c["wall"]), ratio(t2["peak_kib"], c["peak_kib"]),
                         ratio(q.get("avg_min_angle"), cq.get("avg_min_angle")),
                         ratio(q.get("min_angle"), cq.get("min_angle")),
                         ratio(q.get("hausdorff"), cq.get("hausdorff"))])
        parts += [f"### CGAL {meta['cgal_version']} `isotropic_remeshing` ({meta['cgal_iterations']} iterations, "
                  "edge length calibrated to N; ratios are isoremesh / CGAL)", "",
                  table(header, rows, ["---", "---:", "---:", "---:", "---:", "---:", "---:", "---:", "---:", "---:",
                                       "---:", "---:", "---:"]), ""]
    else:
        parts += [f"CGAL: {meta['cgal_version']}", ""]
    return "\n".join(parts)


def cgal_version() -> str:
    header = Path("/usr/include/CGAL/version.h")
    if header.exists():
        for line in header.read_text().splitlines():
            if line.startswith("#define CGAL_VERSION ") and "NR" not in line:
                return line.split()[2]
    return "?"


def machine() -> tuple:
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return cpu, os.cpu_count()


def git_commit() -> str:
    try:
        commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True).stdout.strip()
        return commit + (" + uncommitted changes" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "?"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", type=Path, default=ROOT / "build" / "release", help="build folder")
    parser.add_argument("--isoremesh", type=Path, help="the CLI to measure (default BUILD/isoremesh)")
    parser.add_argument("--runs", type=int, default=5, help="runs per configuration (default 5)")
    parser.add_argument("--quick", action="store_true", help="skip the 1.25M-vertex case")
    parser.add_argument("--cases", help="comma-separated case names to run (default: all)")
    parser.add_argument("--meshes", type=Path, default=ROOT.parent / "shared" / "meshes",
                        help="folder of the benchmark meshes (default ../shared/meshes)")
    parser.add_argument("--out", type=Path, help="work folder for outputs and logs (default BUILD/bench)")
    parser.add_argument("--no-cgal", action="store_true", help="do not run the CGAL reference")
    parser.add_argument("--cgal-iterations", type=int, default=10, help="CGAL remeshing iterations (default 10)")
    parser.add_argument("--io", action="store_true", help="also run the I/O benchmark (bench_io_bench)")
    parser.add_argument("--per-core", choices=["small", "all", "none"], default="small",
                        help="also run one thread pinned to each of two CPUs: for the small cases (default), "
                             "all cases, or none")
    parser.add_argument("--no-build", action="store_true", help=argparse.SUPPRESS)  # handled by run.sh
    args = parser.parse_args()
    if args.runs < 1:
        parser.error("--runs must be positive")

    build = args.build.resolve()
    tools = {"isoremesh": (args.isoremesh or build / "isoremesh").resolve(),
             "measure": build / "bench" / "bench_driver_measure"}
    for name, path in tools.items():
        if not path.exists():
            log(f"bench: {path} is missing: build the targets isoremesh_cli and bench_driver_measure in {build}")
            return 2
    cgal = build / "bench" / "bench_cgal_remesh"
    cgal_note = ""
    if args.no_cgal:
        cgal_note = "not run (--no-cgal)"
    elif cgal.exists():
        tools["cgal"] = cgal
    else:
        cgal_note = ("not built: install it with scripts/install-bench-deps.sh, then `cmake --build BUILD "
                     "--target bench_cgal_remesh` (bench/run.sh does both the build and a re-configure)")
    out = (args.out or build / "bench").resolve()
    out.mkdir(parents=True, exist_ok=True)

    selected = CASES
    if args.cases:
        names = {n.strip() for n in args.cases.split(",")}
        selected = [c for c in CASES if c.name in names or c.name.split()[0] in names]

    cpu, cores = machine()
    meta = {"date": time.strftime("%Y-%m-%d %H:%M"), "commit": git_commit(), "cpu": cpu, "cores": cores,
            "runs": args.runs, "load_before": f"{os.getloadavg()[0]:.1f}",
            "cgal_version": cgal_version() if "cgal" in tools else cgal_note,
            "cgal_iterations": args.cgal_iterations, "cgal_available": "cgal" in tools}
    entries = []
    for case in selected:
        if args.quick and case.large:
            log(f"{case.name}: skipped (--quick)")
            entries.append({"case": case.name, "file": case.file, "vertices": case.vertices,
                            "features": case.features_deg, "skipped": "--quick"})
        else:
            entries.append(run_case(case, args, tools, args.meshes, out))
    meta["load_after"] = f"{os.getloadavg()[0]:.1f}"

    text = markdown(entries, meta)
    if args.io:
        io_bench = build / "bench" / "bench_io_bench"
        if io_bench.exists():
            log("I/O benchmark (bench_io_bench)")
            p = subprocess.run([str(io_bench), "-", str(args.runs)], stdout=subprocess.PIPE, text=True)
            text += "\n### I/O (bench_io_bench)\n\n" + p.stdout
        else:
            text += "\nI/O benchmark: bench_io_bench not built\n"
    (out / "bench.md").write_text(text + "\n")
    (out / "bench.json").write_text(json.dumps({"meta": meta, "cases": entries}, indent=2) + "\n")
    print(text)
    log(f"bench: tables in {out / 'bench.md'}, raw figures in {out / 'bench.json'}")
    failed = any(any(v.get("failed") for k, v in e.items() if k.startswith("isoremesh_t"))
                 or ("skipped" not in e and not e.get("identical_outputs")) for e in entries)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
