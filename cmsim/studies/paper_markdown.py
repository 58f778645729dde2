"""The Markdown text of the paper report, from the numbers of :func:`cmsim.studies.paper.study_numbers`."""

from __future__ import annotations

__all__ = ["report_markdown"]


def _um(x: float) -> str:
    return f"{x * 1e6:.3f}"


def _pct(x: float) -> str:
    return f"{100.0 * x:+.1f} %"


def report_markdown(numbers: dict, figures: dict[int, str]) -> str:
    """The report: settings, then one section per figure with its numbers and the seed's finding."""
    s = numbers["settings"]
    lines = [
        "# The seed paper's sections 4 and 5, reproduced",
        "",
        f"The paper's transmission at {s['speed_rpm']:g} rpm (GMF {numbers['gmf_hz']:.3f} Hz), "
        f"records of {s['duration_s']:g} s at {s['sample_rate_hz']:g} Hz after a settle time of "
        f"{s['settle_s']:g} s, started from the static equilibrium, exact ball kinematics, no noise. "
        f"Torques: {', '.join(f'{t:g}' for t in s['torques_nm'])} N m. The numbers below are also in "
        "`report.json` (SI units).",
        "",
    ]

    f3 = numbers["figure3"]
    lines += [
        f"## Figure 3: dynamic transmission error at {f3['torque_nm']:g} N m",
        "",
        f"![figure 3]({figures[3]})",
        "",
    ]
    if not numbers["original_model_available"]:
        lines += [
            "The original model (contact solved at every step) is not available in this version of "
            "the dynamic model; the figure shows the two pre-calculated tables.",
            "",
        ]
    lines += ["| model | DTE RMS [um] | DTE mean [um] | RMS of DTE - mean [um] |", "|---|---|---|---|"]
    for c in f3["curves"]:
        lines.append(f"| {c['label']} | {_um(c['dte_rms_m'])} | {_um(c['dte_mean_m'])} | {_um(c['dte_ac_rms_m'])} |")
    lines.append("")
    labels = {c["role"]: c["label"] for c in f3["curves"]}
    for d in f3["relative_differences"]:
        lines.append(
            f"- {labels[d['curve']]} against {labels[d['against']]}: DTE RMS {_pct(d['dte_rms'])}, "
            f"RMS of the fluctuation {_pct(d['dte_ac_rms'])}."
        )
    lines += [
        "",
        "Seed: the table at the run's torque reproduces the original model; the table at 10 N m overestimates the DTE.",
        "",
    ]

    f4 = numbers["figure4"]
    lines += [
        "## Figure 4: bearing orbits against torque",
        "",
        f"![figure 4]({figures[4]})",
        "",
        f"Dashed: the radial play of each ball with the rings concentric "
        f"({numbers['radial_play_m']['1b1'] * 1e6:.2f} um). Bearing 1b1:",
        "",
        "| torque [N m] | mean force [N] | mean x, y [um] | static equilibrium x, y [um] | mean radius [um] "
        "| p-p along LOA [um] | p-p off LOA [um] |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in f4["torques"]:
        b = row["bearings"]["1b1"]
        lines.append(
            f"| {row['torque_nm']:g} | {b['force_mean_n']:.1f} | {_um(b['mean_x_m'])}, {_um(b['mean_y_m'])} "
            f"| {_um(b['static_x_m'])}, {_um(b['static_y_m'])} | {_um(b['mean_radius_m'])} "
            f"| {_um(b['loa_pp_m'])} | {_um(b['oloa_pp_m'])} |"
        )
    lines += [
        "",
        "Seed: higher torque moves the orbit out along the line of action, and the orbits draw closer "
        "as the load grows (the Hertz law stiffens).",
        "",
    ]

    f5 = numbers["figure5"]
    lines += [
        f"## Figure 5: orbit of bearing 1b1 at {f5['torque_nm']:g} N m with friction",
        "",
        f"![figure 5]({figures[5]})",
        "",
        "| friction | p-p along LOA [um] | p-p off LOA [um] | std off LOA [um] |",
        "|---|---|---|---|",
    ]
    for row in f5["frictions"]:
        b = row["bearings"]["1b1"]
        lines.append(f"| {row['friction']:g} | {_um(b['loa_pp_m'])} | {_um(b['oloa_pp_m'])} | {_um(b['oloa_std_m'])} |")
    lines += ["", "Seed: friction widens the orbit off the line of action.", ""]

    f6 = numbers["figure6"]
    lines += [
        "## Figure 6: normalised mesh force of each tooth pair",
        "",
        f"![figure 6]({figures[6]})",
        "",
        f"Force of each pair over T / r_b against the rotation of gear 1; dashed, the same at "
        f"{f6['quasi_static_rpm']:g} rpm (quasi-static), where a pair alone in contact carries T / r_b.",
        "",
        "| torque [N m] | T / r_b [N] | single contact [share of a mesh cycle] | mean force in single contact "
        "| largest pair force | mean mesh force | quasi-static: single contact, mean force in it |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in f6["torques"]:
        lines.append(
            f"| {row['torque_nm']:g} | {row['normaliser_n']:.1f} | {row['single_contact_fraction']:.3f} "
            f"| {row['single_contact_mean']:.3f} | {row['pair_force_max']:.3f} | {row['mesh_force_mean']:.4f} "
            f"| {row['quasi_static_single_contact_fraction']:.3f}, {row['quasi_static_single_contact_mean']:.4f} |"
        )
    lines += [
        "",
        "Seed: lower torque gives a longer single contact with strong changes where the number of "
        "pairs in contact changes; higher torque a shorter, quieter single contact.",
        "",
    ]

    f7 = numbers["figure7"]
    lines += [
        "## Figure 7: spectrum of the bearing 1b1 force along the line of action",
        "",
        f"![figure 7]({figures[7]})",
        "",
        "| torque [N m] | largest line [GMF order] | its amplitude [N] |",
        "|---|---|---|",
    ]
    for row in f7["torques"]:
        lines.append(f"| {row['torque_nm']:g} | {row['largest_line_order']:.3f} | {row['largest_line_n']:.1f} |")
    lines.append("")

    f8 = numbers["figure8"]
    lines += [
        "## Figure 8: the first five GMF harmonics of that force",
        "",
        f"![figure 8]({figures[8]})",
        "",
        "| torque [N m] | 1 x GMF [N] | 2 x | 3 x | 4 x | 5 x | leading |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in f8["torques"]:
        h = " | ".join(f"{v:.1f}" for v in row["harmonics_n"])
        lines.append(f"| {row['torque_nm']:g} | {h} | {row['leading_harmonic']} x GMF |")
    lead = {row["torque_nm"]: row["leading_harmonic"] for row in f8["torques"]}
    groups: dict[int, list[float]] = {}
    for t, k in lead.items():
        groups.setdefault(k, []).append(t)
    summary = "; ".join(f"{k} x GMF leads at {', '.join(f'{t:g}' for t in ts)} N m" for k, ts in groups.items())
    drift = max(row["half_record_drift"] for row in f8["torques"])
    lines += [
        "",
        f"{summary}. Seed: at low torque the second GMF harmonic leads, at high torque the fifth.",
        "",
        f"The harmonics of the first and second halves of each record differ by at most {100 * drift:.2f} % "
        "of the record's largest harmonic: the records are stationary.",
        "",
    ]
    return "\n".join(lines)
