"""`vogen eval GT EST [EST ...]`: ATE, RPE and KITTI drift, as a table or JSON, with plots.

Thin: parse options, read files (vo.eval.readers), call vo.eval.evaluate, print.  Heavy modules
(numpy, scipy, matplotlib) are imported inside the command, so `--help` answers at once.  Every
expected failure (bad file, bad option, degenerate input) is one line on stderr and exit status 2.
"""
from __future__ import annotations


import click



def _fmt(v, spec=".6f"):
    return "-" if v is None else format(v, spec)


def _labels(paths):
    from pathlib import Path

    names = [Path(p).name for p in paths]
    if len(set(names)) == len(names):
        return names
    return [str(p) for p in paths]


def _dedupe_line(d) -> str:
    return (f"duplicates {d['reference']} reference and {d['estimate']} estimate poses dropped "
            f"(equal timestamps; kept the {d['keep']} of each)")


def _detail_table(ev) -> str:
    from vo.eval.stats import STAT_NAMES

    a = ev.alignment
    lines = [f"reference  {ev.reference}",
             f"estimate   {ev.estimate}",
             f"poses      {ev.poses}" + (f" (associated within {ev.association.max_diff} s)" if ev.association else ""),
             f"alignment  {a.method}" + (f", scale {a.scale:.6f}" if a.method in ("sim3", "scale") else "")
             + (f", fitted on the first {a.n_aligned} poses" if a.n_aligned and a.n_aligned < ev.poses else "")]
    if ev.deduplicated is not None:
        lines.append(_dedupe_line(ev.deduplicated))
    if ev.orthonormalized_max_deviation is not None:
        lines.append(f"rotations  projected onto SO(3); largest |R^T R - I| was {ev.orthonormalized_max_deviation:.3g}")
    lines.append("")
    head = f"{'':<16}" + "".join(f"{s:>13}" for s in STAT_NAMES)
    lines.append(head)
    rp = ev.rpe
    for label, st in ((f"ATE trans (m)", ev.ate_trans), ("ATE rot (deg)", ev.ate_rot),
                      ("RPE trans (m)", ev.rpe_trans), ("RPE rot (deg)", ev.rpe_rot)):
        lines.append(f"{label:<16}" + "".join(f"{getattr(st, s):>13.6f}" for s in STAT_NAMES))
    lines.append(f"(RPE: delta {rp.delta:g} {rp.unit}, {len(rp.pairs)} pairs)")
    k = ev.kitti
    lines.append("")
    if k is None or k.segments == 0:
        lines.append("KITTI drift: no 100-800 m segment fits in this trajectory")
    else:
        lines.append(f"KITTI drift ({k.precision}, {k.segments} segments of 100-800 m every 10 frames): "
                     f"t_rel {k.t_rel_pct:.6f} %   r_rel {k.r_rel_deg_per_100m:.6f} deg/100 m")
        if k.precision == "devkit":
            lines.append(f"  devkit stats.txt: {k.stats_txt}")
        lines.append(f"  {'length (m)':>10} {'n':>6} {'t_rel (%)':>11} {'r_rel (deg/100m)':>17}")
        for r in k.per_length:
            lines.append(f"  {r['length_m']:>10.0f} {r['n']:>6d} {r['t_rel_pct']:>11.4f} {r['r_rel_deg_per_100m']:>17.4f}")
        if k.per_speed:
            lines.append(f"  {'speed (km/h)':>12} {'n':>4} {'t_rel (%)':>11} {'r_rel (deg/100m)':>17}")
            for r in k.per_speed:
                lines.append(f"  {r['speed_mps'] * 3.6:>12.1f} {r['n']:>4d} {r['t_rel_pct']:>11.4f} "
                             f"{r['r_rel_deg_per_100m']:>17.4f}")
    return "\n".join(lines)


def _comparison_table(evs, labels) -> str:
    cols = ("poses", "scale", "ATE t rmse m", "ATE r rmse deg", "RPE t rmse m", "RPE r rmse deg",
            "t_rel %", "r_rel deg/100m")
    w = max(12, max(len(s) for s in labels) + 2)
    out = [f"reference: {evs[0].reference}   alignment: {evs[0].alignment.method}   "
           f"RPE delta: {evs[0].rpe.delta:g} {evs[0].rpe.unit}",
           f"{'estimate':<{w}}" + "".join(f"{c:>16}" for c in cols)]
    for lab, ev in zip(labels, evs):
        k = ev.kitti
        vals = [f"{ev.poses:>16d}", f"{ev.alignment.scale:>16.6f}",
                f"{ev.ate_trans.rmse:>16.6f}", f"{ev.ate_rot.rmse:>16.6f}",
                f"{ev.rpe_trans.rmse:>16.6f}", f"{ev.rpe_rot.rmse:>16.6f}",
                f"{_fmt(k.t_rel_pct if k else None, '.4f'):>16}",
                f"{_fmt(k.r_rel_deg_per_100m if k else None, '.4f'):>16}"]
        out.append(f"{lab:<{w}}" + "".join(vals))
    for lab, ev in zip(labels, evs):
        if ev.deduplicated is not None and (ev.deduplicated["reference"] or ev.deduplicated["estimate"]):
            out.append(f"{lab}: {_dedupe_line(ev.deduplicated)}")
    return "\n".join(out)


@click.command(name="eval", context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("gt", metavar="GT")
@click.argument("estimates", metavar="EST [EST ...]", nargs=-1, required=True)
@click.option("--format", "fmt", type=click.Choice(["auto", "kitti", "tum", "euroc"]), default="auto",
              show_default=True,
              help="Pose file format (auto: by content; EuRoC has nanosecond stamps or its #timestamp header, "
                   "TUM 8 columns in seconds, KITTI 12 columns and no .csv; an ambiguous file needs --format).")
@click.option("--est-format", type=click.Choice(["auto", "kitti", "tum", "euroc"]), default=None,
              help="Format of the estimates when it differs from --format (e.g. EuRoC GT, TUM estimate).")
@click.option("--times", type=str, default=None,
              help="KITTI times.txt giving the timestamps of the KITTI files (else frame indices).")
@click.option("--align", "align_method", type=click.Choice(["se3", "sim3", "scale", "origin", "none"]),
              default="se3", show_default=True,
              help="Umeyama SE(3), Sim(3) (monocular), scale only, first-pose origin, or none.")
@click.option("--align-first", type=int, default=0, show_default=True,
              help="Fit the alignment on the first N poses only (0: all).")
@click.option("--rpe-delta", type=float, default=1, show_default=True, help="RPE pair distance.")
@click.option("--rpe-unit", type=click.Choice(["frames", "m"]), default="frames", show_default=True,
              help="Unit of --rpe-delta: frames, or metres travelled.")
@click.option("--all-pairs", is_flag=True, help="RPE over all pairs at distance delta, not consecutive ones.")
@click.option("--pairs-from-reference", is_flag=True, help="Choose RPE pairs on the reference path.")
@click.option("--max-diff", type=float, default=0.01, show_default=True,
              help="Association tolerance in seconds (inclusive).")
@click.option("--offset", type=float, default=0.0, show_default=True,
              help="Time offset added to the estimate stamps before association.")
@click.option("--devkit-precision", is_flag=True,
              help="KITTI drift in the devkit's single precision (reproduces its printed numbers).")
@click.option("--orthonormalize", is_flag=True,
              help="Project input rotations onto SO(3) instead of rejecting ones off by more than 1e-6.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object (a list for several estimates).")
@click.option("--dedupe", type=click.Choice(["first", "last"]), default=None,
              help="Keep the first (or last) pose of equal consecutive timestamps (default: refuse them). "
                   "'first' matches evo on traj.reduce_to_ids(np.unique(traj.timestamps, return_index=True)[1]).")
@click.option("--plot", "plot_dir", type=str, default=None, help="Write PNG plots into this directory.")
@click.option("--overwrite", is_flag=True,
              help="Replace PNGs in the --plot directory that vogen eval did not write (its own are replaced).")
def eval_command(gt, estimates, fmt, est_format, times, align_method, align_first, rpe_delta, rpe_unit,
                 all_pairs, pairs_from_reference, max_diff, offset, devkit_precision, orthonormalize,
                 as_json, dedupe, plot_dir, overwrite):
    """Evaluate estimated trajectories against ground truth GT: ATE (evo's APE), RPE and KITTI drift.

    Numbers match evo (APE/RPE, same alignment and pair rules) and the KITTI odometry devkit
    (t_rel, r_rel over 100-800 m segments). Several estimates give one comparison table.
    """
    _run(gt, estimates, fmt, est_format, times, align_method, align_first, rpe_delta, rpe_unit,
         all_pairs, pairs_from_reference, max_diff, offset, devkit_precision, orthonormalize,
         as_json, dedupe, plot_dir, overwrite)


def _check_options(rpe_delta, rpe_unit, align_method, align_first, max_diff, offset):
    import math

    from vo.eval.errors import EvalError

    for name, v in (("--rpe-delta", rpe_delta), ("--max-diff", max_diff), ("--offset", offset)):
        if not math.isfinite(v):
            raise EvalError(f"{name} must be a finite number, got {v}")
    if rpe_delta <= 0:
        raise EvalError(f"--rpe-delta must be > 0, got {rpe_delta:g}")
    if rpe_unit == "frames" and float(rpe_delta) != int(rpe_delta):
        raise EvalError(f"--rpe-delta {rpe_delta:g} must be a whole number of frames (or use --rpe-unit m)")
    if max_diff < 0:
        raise EvalError(f"--max-diff must be >= 0 s, got {max_diff:g}")
    if align_first < 0:
        raise EvalError(f"--align-first must be >= 0 (0: fit on all poses), got {align_first}")
    if align_first and align_method in ("origin", "none"):
        raise EvalError(f"--align-first applies to --align se3, sim3 and scale, not {align_method}")


def _run(gt, estimates, fmt, est_format, times, align_method, align_first, rpe_delta, rpe_unit,
         all_pairs, pairs_from_reference, max_diff, offset, devkit_precision, orthonormalize,
         as_json, dedupe=None, plot_dir=None, overwrite=False):
    import json

    from vo.eval import EvalOptions, evaluate
    from vo.eval.errors import EvalError
    from vo.eval.readers import read_trajectory

    _check_options(rpe_delta, rpe_unit, align_method, align_first, max_diff, offset)
    labels = _labels(estimates)
    bases = [lab.replace("/", "_").rsplit(".", 1)[0] for lab in labels]
    if len(set(bases)) < len(bases):         # est.txt and est.tum: keep the suffix
        bases = [lab.replace("/", "_") for lab in labels]
    if plot_dir is not None:                 # before anything is computed: nothing half-done
        from vo.tools.plots import check_plot_dir

        check_plot_dir(plot_dir, bases, overwrite)
    elif overwrite:
        raise EvalError("--overwrite applies to --plot only")
    opts = EvalOptions(align=align_method, n_align=align_first or None,
                       rpe_delta=int(rpe_delta) if rpe_unit == "frames" else rpe_delta, rpe_unit=rpe_unit,
                       all_pairs=all_pairs, pairs_from_reference=pairs_from_reference, max_diff=max_diff,
                       offset=offset, precision="devkit" if devkit_precision else "float64",
                       orthonormalize=orthonormalize, dedupe=dedupe)
    ref = read_trajectory(gt, fmt, times if fmt in ("auto", "kitti") else None)
    if times is not None and ref.stamps is None:
        raise EvalError(f"{gt}: --times applies to KITTI files only")
    efmt = est_format or fmt
    evs = []
    for path in estimates:
        est = read_trajectory(path, efmt, times if efmt in ("auto", "kitti") and _is_kitti(path, efmt) else None)
        evs.append(evaluate(ref, est, EvalOptions(**vars(opts))))

    if as_json:
        objs = [ev.as_dict() for ev in evs]
        click.echo(json.dumps(objs[0] if len(objs) == 1 else objs, indent=2))
    elif len(evs) == 1:
        click.echo(_detail_table(evs[0]))
    else:
        click.echo(_comparison_table(evs, labels))

    if plot_dir is not None:                 # after the results: a failing write cannot hide them
        from vo.tools.plots import plot_evaluation

        for base, ev in zip(bases, evs):
            plot_evaluation(ev, plot_dir, label=base)


def _is_kitti(path, fmt) -> bool:
    if fmt == "kitti":
        return True
    from vo.eval.readers import detect_format

    return detect_format(path) == "kitti"


if __name__ == "__main__":  # pragma: no cover
    eval_command()
