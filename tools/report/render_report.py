#!/usr/bin/env python3
"""Draws a skinspace report (gamut, similarity or metamerism) into one self-contained HTML page.

    render_report.py REPORT.json OUT.html

Reads only the JSON that `skinspace report` wrote (src/report computes every number); this
script draws. Figures: matplotlib (Debian python3-matplotlib), Agg backend, embedded as base64
PNG, so the page opens offline. Errors go to stderr with exit status 1.
"""
import base64
import html
import io
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PARAM_NAMES = ["melanin", "eumelanin ratio", "blood", "oxygenation", "thickness (um)"]
SET_COLORS = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]


def esc(text):
    return html.escape(str(text))


def num(v, digits=3):
    if v is None:
        return "n/a"
    if isinstance(v, float) and not np.isfinite(v):
        return "n/a"
    return f"{v:.{digits}g}" if abs(v) < 1e4 else f"{v:.0f}"


def arr(values):
    """JSON list (None for NaN) -> float array with NaN."""
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def box(summary, raw, label=""):
    """matplotlib bxp() stats from a JSON distribution summary (no statistics computed here):
    box q25-q75, line median, whiskers p5-p95, points = values beyond the whiskers."""
    def val(k):
        v = summary.get(k)
        return np.nan if v is None else float(v)
    lo, hi = val("p5"), val("p95")
    raw = arr(raw)
    fliers = raw[np.isfinite(raw) & ((raw < lo) | (raw > hi))]
    return dict(label=label, med=val("median"), q1=val("q25"), q3=val("q75"), whislo=lo, whishi=hi, fliers=fliers)

BOX_NOTE = "Boxes: 25th-75th percentile, line: median, whiskers: 5th-95th percentile, dots: beyond."


def figure_html(fig, caption):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return (f'<figure><img src="data:image/png;base64,{data}" alt="{esc(caption)}">'
            f"<figcaption>{esc(caption)}</figcaption></figure>")


def table_html(header, rows):
    out = ["<table><tr>" + "".join(f"<th>{esc(h)}</th>" for h in header) + "</tr>"]
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in r) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def notes_html(sets):
    parts = []
    for s in sets:
        notes = s.get("notes") or []
        if notes:
            items = "".join(f"<li>{esc(n)}</li>" for n in notes)
            parts.append(f"<details><summary>{esc(s['label'])}: {len(notes)} spectra with filled bands"
                         f"</summary><ul>{items}</ul></details>")
    return "".join(parts)


def set_color(i):
    return SET_COLORS[i % len(SET_COLORS)]


# ---------------------------------------------------------------- gamut

def density_panel(ax, dens, xlabel, ylabel):
    xe, ye = np.array(dens["x_edges"]), np.array(dens["y_edges"])
    counts = np.array(dens["counts"], dtype=float)
    xc, yc = 0.5 * (xe[1:] + xe[:-1]), 0.5 * (ye[1:] + ye[:-1])
    with np.errstate(divide="ignore"):
        logc = np.where(counts > 0, np.log10(counts), np.nan)
    top = max(1.0, float(np.ceil(np.nanmax(logc)))) if np.isfinite(logc).any() else 1.0
    filled = ax.contourf(xc, yc, logc.T, levels=np.arange(0, top + 0.25, 0.5), cmap="Greys", alpha=0.85)
    ax.contour(xc, yc, (counts > 0).T.astype(float), levels=[0.5], colors="k", linewidths=0.8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    return filled


def render_gamut(r):
    t = r["table"]
    sets = r["sets"]
    body = [f"<h1>Gamut report</h1><p>Table <code>{esc(t['path'])}</code>: {t['nodes']} nodes, "
            f"{t['samples']} forward-map colours (refine {t['refine']}). CIELAB under "
            f"{esc(r['settings']['illuminant'])}, {esc(r['settings']['observer'])} observer. Table gamut "
            f"volume {num(t['volume_de_ab3'], 4)} (dE*ab)^3: occupancy grid of {num(t['voxel_de_ab'])} dE*ab "
            f"voxels closed by {t['closing_voxels']} voxel(s).</p>"]
    if sets:
        rows = []
        for s in sets:
            rows.append([s["label"], s["count"], f"{100 * s['coverage_inside']:.1f} %",
                         f"{100 * s['coverage_near']:.1f} %", num(s["nearest_de00_median"]),
                         num(s["nearest_de00_max"])])
        body.append("<h2>Coverage</h2>")
        body.append(table_html(["measured set", "spectra", "inside table gamut",
                                f"within dE00 {num(r['settings']['near_de00'])} of a table colour",
                                "median nearest dE00", "max nearest dE00"], rows))
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.6))
    filled = density_panel(axes[0], t["density_ab"], "a* (CIELAB)", "b* (CIELAB)")
    density_panel(axes[1], t["density_lb"], "b* (CIELAB)", "L* (CIELAB)")
    for i, s in enumerate(sets):
        lab = np.array(s["lab"], dtype=float).reshape(-1, 3)
        inside = np.array(s["inside"], dtype=bool)
        c = set_color(i)
        for ax, (xi, yi) in ((axes[0], (1, 2)), (axes[1], (2, 0))):
            ax.scatter(lab[inside, xi], lab[inside, yi], s=18, color=c, edgecolor="k", linewidth=0.3,
                       label=f"{s['label']} inside ({s['count_inside']})")
            if (~inside).any():
                ax.scatter(lab[~inside, xi], lab[~inside, yi], s=22, facecolor="none", edgecolor=c,
                           linewidth=1.0, label=f"{s['label']} outside ({s['count'] - s['count_inside']})")
    axes[0].set_title("a*-b* plane")
    axes[1].set_title("L*-b* plane")
    cb = fig.colorbar(filled, ax=axes, shrink=0.85, pad=0.02)
    cb.set_ticks(np.arange(0, filled.levels[-1] + 0.01, 1.0))
    cb.set_ticklabels([f"{10 ** k:,.0f}" for k in np.arange(0, filled.levels[-1] + 0.01, 1.0)])
    bin_edge = t["density_ab"]["x_edges"][1] - t["density_ab"]["x_edges"][0]
    cb.set_label(f"table colours per {bin_edge:g} x {bin_edge:g} bin (log scale)")
    if sets:
        axes[1].legend(loc="lower right", fontsize=8, framealpha=0.9)
    body.append(figure_html(fig, "Table colour density (grey; black line = extent of the table's colours) and "
                                 "measured colours (filled: inside the 3-D table gamut, hollow: outside). Both planes "
                                 "are projections: a colour outside the gamut can still lie over the grey area."))

    fig, ax = plt.subplots(figsize=(11, 4.2))
    edges = np.array(t["ita"]["edges"])
    width = edges[1] - edges[0]
    for k, cat in enumerate(r["ita_categories"]):
        ax.axvspan(cat["min_deg"], cat["max_deg"], color="0.93" if k % 2 == 0 else "0.86", zorder=0)
        ax.text(0.5 * (cat["min_deg"] + cat["max_deg"]), 1.01 + 0.05 * (k % 2), cat["name"],
                transform=ax.get_xaxis_transform(), ha="center", va="bottom", fontsize=8)
    ax.step(edges, np.append(t["ita"]["fraction"], t["ita"]["fraction"][-1]), where="post", color="k",
            label="table colours", linewidth=1.5)
    n = max(len(sets), 1)
    for i, s in enumerate(sets):
        frac = np.array(s["ita_fraction"], dtype=float)
        ax.bar(edges[:-1] + width * (i + 0.5) / n, frac, width=width / n, align="center",
               color=set_color(i), alpha=0.8, label=f"{s['label']} ({s['count']})")
    ax.set_xlim(-90, 90)
    ax.set_xlabel("ITA (degrees) = atan2(L* - 50, b*)")
    ax.set_ylabel("share of colours per 5-degree bin")
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3, axis="y")
    body.append(figure_html(fig, "Individual typology angle: table colours vs measured sets, with the "
                                 "Del Bino & Bernerd (2013) skin categories."))
    if sets:
        fig, ax = plt.subplots(figsize=(11, 3.8))
        for i, s in enumerate(sets):
            near = np.sort(arr(s["nearest_de00"]))
            near = near[np.isfinite(near)]
            ax.step(near, np.arange(1, len(near) + 1) / len(near), where="post", color=set_color(i),
                    label=s["label"])
        ax.axvline(r["settings"]["near_de00"], color="k", linestyle="--", linewidth=1, label="dE00 = 1")
        ax.set_xscale("log")
        ax.set_xlabel("dE00 from each measured colour to the nearest table colour")
        ax.set_ylabel("cumulative share of the set")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both")
        body.append(figure_html(fig, "Distance to the table: cumulative distribution per measured set."))
    body.append(notes_html(sets))
    return "Gamut report", body


# ---------------------------------------------------------------- similarity

METRICS = [("rms", "RMS (reflectance)"), ("gfc", "GFC"), ("angle_deg", "spectral angle (degrees)")]


def render_similarity(r):
    sets = r["sets"]
    rv, rf = r["ranges_nm"]["vis"], r["ranges_nm"]["full"]
    body = [f"<h1>Spectral similarity report</h1><p>Table <code>{esc(r['table']['path'])}</code> "
            f"({r['table']['nodes']} nodes). For each measured spectrum: the <b>closest</b> table spectrum "
            f"(least RMS over the measured bands) and the <b>recovered</b> spectrum (its D65 RGB through the "
            f"inverse, what a texture gets). Only measured bands count (filled gaps never do); "
            f"vis = {rv[0]:g}-{rv[1]:g} nm, full = measured range within {rf[0]:g}-{rf[1]:g} nm.</p>"]
    rows = []
    for s in sets:
        for which in ("closest", "recovered", "baseline"):
            if which not in s["summary"]:
                continue
            row = [s["label"], which]
            for rng in ("vis", "full"):
                sm = s["summary"][which][rng]
                row += [f"{num(sm['rms']['median'])} / {num(sm['rms']['p95'])}",
                        f"{num(sm['gfc']['median'], 5)} / {num(sm['gfc']['min'], 5)}",
                        f"{num(sm['angle_deg']['median'])} / {num(sm['angle_deg']['p95'])}"]
            full = s["summary"][which]["full"]
            for key in ("nir_750_850", "nir_850_950"):
                row.append(num(full[key]["median"]) if key in full else "-")
            rows.append(row)
    body.append("<h2>Summary</h2>")
    body.append(table_html(["set", "model spectrum", "RMS vis (median / p95)", "GFC vis (median / min)",
                            "angle vis deg (median / p95)", "RMS full (median / p95)", "GFC full (median / min)",
                            "angle full deg (median / p95)", "model / measured 750-850 nm (median)",
                            "model / measured 850-950 nm (median)"], rows))
    fit_on = "; ".join(f"{esc(s['label'])}: {esc(s['baseline']['fit_on'])}" for s in sets if "baseline" in s)
    if fit_on:
        body.append(f"<p><b>baseline</b> = the mean measured spectrum scaled to each target's D65 Y (the trivial "
                    f"answer the model has to beat), fitted on: {fit_on}. Model / measured = median ratio over the "
                    "measured bands in the range (1 = right level; - = not measured there).</p>")
    fig, axes = plt.subplots(2, 3, figsize=(14, 7.5))
    for col, (key, label) in enumerate(METRICS):
        for row, rng in enumerate(("vis", "full")):
            ax = axes[row, col]
            data, positions, colors, alphas = [], [], [], []
            for i, s in enumerate(sets):
                for j, which in enumerate(("closest", "recovered")):
                    data.append(box(s["summary"][which][rng][key], s[which][rng][key]))
                    positions.append(3 * i + j)
                    colors.append(set_color(i))
                    alphas.append(0.35 if j == 0 else 0.85)
            bp = ax.bxp(data, positions=positions, patch_artist=True, widths=0.7, showfliers=True)
            for patch, c, a in zip(bp["boxes"], colors, alphas):
                patch.set_facecolor(c)
                patch.set_alpha(a)
            ax.set_xticks(positions)
            ax.set_xticklabels(["closest", "recovered"] * len(sets), fontsize=8)
            ax.set_ylabel(f"{label}, {rng}")
            ax.grid(alpha=0.3, axis="y")
            if key == "rms":
                ax.set_ylim(bottom=0)
    handles = [matplotlib.patches.Patch(color=set_color(i), label=s["label"]) for i, s in enumerate(sets)]
    fig.legend(handles=handles, loc="lower center", ncol=max(1, len(sets)), fontsize=9,
               bbox_to_anchor=(0.5, -0.02))
    fig.suptitle("Distributions over each set's spectra (top: 380-780 nm, bottom: measured range up to 1000 nm)")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    body.append(figure_html(fig, "RMS, goodness-of-fit coefficient and spectral angle of the closest and the "
                                 f"recovered table spectra. {BOX_NOTE}"))
    wl = np.array(r["table"]["wavelength_nm"], dtype=float)
    for i, s in enumerate(sets):
        worst = s["worst"]
        if not worst:
            continue
        ncol = 2
        nrow = (len(worst) + ncol - 1) // ncol
        fig, axes = plt.subplots(nrow, ncol, figsize=(13, 3.6 * nrow), squeeze=False)
        for k, w in enumerate(worst):
            ax = axes[k // ncol, k % ncol]
            mw = np.array(w["wavelength_nm"], dtype=float)
            mv = arr(w["measured"])
            mask = np.array(w["measured_mask"], dtype=bool)
            ax.plot(mw[mask], mv[mask], "o", color="k", markersize=2.5, label="measured")
            ax.plot(wl, w["recovered"], color=set_color(i), label=f"recovered (RMS {num(w['recovered_rms_full'])})")
            ax.plot(wl, w["closest"], color="0.4", linestyle="--",
                    label=f"closest table (RMS {num(w['closest_rms_full'])})")
            ax.axvspan(780, wl.max(), color="0.92", zorder=0)
            ax.set_xlim(wl.min(), wl.max())
            ax.set_ylim(bottom=0)
            ax.set_title(f"{w['name']}", fontsize=10)
            ax.set_xlabel("wavelength (nm)")
            ax.set_ylabel("reflectance")
            ax.legend(fontsize=7, loc="upper left")
            ax.grid(alpha=0.3)
        for k in range(len(worst), nrow * ncol):
            axes[k // ncol, k % ncol].axis("off")
        fig.tight_layout()
        body.append(f"<h2>Worst cases: {esc(s['label'])}</h2>")
        lo, hi = s["measured_range_nm"]
        body.append(figure_html(fig, f"{s['label']}: the {len(worst)} spectra with the largest recovered RMS "
                                     f"(full range). Only the measured bands ({lo:g}-{hi:g} nm) are compared; "
                                     "grey band = beyond 780 nm (no effect on colour)."))
    body.append(notes_html(sets))
    return "Spectral similarity report", body


# ---------------------------------------------------------------- metamerism

def pairs_html(r, top, title):
    ref, tests = r["reference"], r["illuminants"]
    out = [f"<h3>{esc(title)}</h3>"]
    if not top:
        out.append("<p>No matching pair.</p>")
        return "".join(out)
    rows = []
    for k, p in enumerate(top):
        worst_ill = max(tests, key=lambda n: p["index"][n])
        for side in (0, 1):
            rows.append([f"{k + 1}{'ab'[side]}", p["nodes"][side]] + [num(v, 3) for v in p["params"][side]] +
                        ([num(p["de00_reference"]), f"{num(p['max_index'])} ({worst_ill})"] if side == 0
                         else ["", ""]))
    out.append(table_html(["pair", "node"] + PARAM_NAMES + [f"dE00 {ref}", "max M_t (illuminant)"], rows))
    wl = np.array(r["table"]["wavelength_nm"], dtype=float)
    ncol = 3
    nrow = (len(top) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(14, 3.4 * nrow), squeeze=False)
    for k, p in enumerate(top):
        ax = axes[k // ncol, k % ncol]
        worst_ill = max(tests, key=lambda n: p["index"][n])
        ax.plot(wl, p["spectra"][0], color="#d62728", label=f"{k + 1}a node {p['nodes'][0]}")
        ax.plot(wl, p["spectra"][1], color="#1f77b4", linestyle="--", label=f"{k + 1}b node {p['nodes'][1]}")
        ax.axvspan(780, wl.max(), color="0.92", zorder=0)
        ax.set_xlim(wl.min(), wl.max())
        ax.set_title(f"pair {k + 1}: dE00 {ref} {num(p['de00_reference'], 2)}, M_t {num(p['max_index'], 3)} "
                     f"under {worst_ill}", fontsize=9)
        ax.set_xlabel("wavelength (nm)")
        ax.set_ylabel("reflectance")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    for k in range(len(top), nrow * ncol):
        axes[k // ncol, k % ncol].axis("off")
    fig.tight_layout()
    out.append(figure_html(fig, f"{title}: spectra of each pair; grey band = beyond 780 nm (no effect on colour)."))
    return "".join(out)


def render_metamerism(r):
    ref, tests = r["reference"], r["illuminants"]
    sets, pairs = r["sets"], r["pairs"]
    body = [f"<h1>Illuminant metamerism report</h1><p>Reference {esc(ref)}, test illuminants "
            f"{esc(', '.join(tests))}; CIE 1931 2-degree observer; CIELAB relative to each illuminant's white. "
            "Metamerism index M_t: CIE special index for a change in illuminant with the multiplicative "
            f"correction for the residual mismatch under {esc(ref)}, measured by dE00.</p>"]
    for i, s in enumerate(sets):
        body.append(f"<h2>Measured vs recovered: {esc(s['label'])} ({s['count']} spectra)</h2>")
        rows = []
        for ill in [ref] + tests:
            sm = s["summary"][ill]
            idx = sm.get("index")
            rows.append([ill, num(sm["de00"]["median"]), num(sm["de00"]["p95"]), num(sm["de00"]["max"]),
                         num(idx["median"]) if idx else "-", num(idx["p95"]) if idx else "-",
                         num(idx["max"]) if idx else "-"])
        body.append(table_html(["illuminant", "dE00 median", "dE00 p95", "dE00 max", "M_t median", "M_t p95",
                                "M_t max"], rows))
        fig, axes = plt.subplots(1, 2, figsize=(14, 4.6))
        names = [ref] + tests
        axes[0].bxp([box(s["summary"][n]["de00"], s["de00"][n], n) for n in names], patch_artist=True,
                    boxprops=dict(facecolor=set_color(i), alpha=0.5))
        axes[0].set_ylabel("dE00, measured vs recovered")
        axes[0].set_title(f"plain difference under each illuminant ({ref}: the inverse's residual)", fontsize=10)
        axes[1].bxp([box(s["summary"][n]["index"], s["index"][n], n) for n in tests], patch_artist=True,
                    boxprops=dict(facecolor=set_color(i), alpha=0.8))
        axes[1].set_ylabel("metamerism index M_t (dE00)")
        axes[1].set_title(f"after correcting the {ref} mismatch", fontsize=10)
        for ax in axes:
            ax.tick_params(axis="x", labelsize=8, rotation=30)
            ax.grid(alpha=0.3, axis="y")
            ax.set_ylim(bottom=0)
        fig.tight_layout()
        body.append(figure_html(fig, f"{s['label']}: distribution over the set's spectra, per illuminant. {BOX_NOTE}"))

    body.append(f"<h2>Table pairs that match under {esc(ref)}</h2>")
    body.append(f"<p>{pairs['count']} pairs of table nodes within dE00 {num(pairs['match_de00'])} under {esc(ref)} "
                f"(candidates: each node's {pairs['pair_knn']} nearest nodes in CIELAB).</p>")
    if pairs["count"] > 0:
        fig, axes = plt.subplots(1, 2, figsize=(14, 4.6))
        x = np.arange(len(tests))
        summ = pairs["index_summary"]
        med = [summ[n]["median"] for n in tests]
        p95 = [summ[n]["p95"] for n in tests]
        mx = [summ[n]["max"] for n in tests]
        axes[0].bar(x - 0.2, med, width=0.4, label="median", color="#1f77b4")
        axes[0].bar(x + 0.2, p95, width=0.4, label="95th percentile", color="#ff7f0e")
        axes[0].plot(x, mx, "k_", markersize=14, label="max")
        axes[0].set_xticks(x)
        axes[0].set_xticklabels(tests, rotation=30, fontsize=8)
        axes[0].set_ylabel("metamerism index M_t (dE00)")
        axes[0].legend(fontsize=8)
        axes[0].grid(alpha=0.3, axis="y")
        edges = np.array(pairs["index_hist"]["edges"])
        for k, n in enumerate(tests):
            counts = np.array(pairs["index_hist"]["counts"][n], dtype=float)
            axes[1].step(edges, np.append(counts, counts[-1]), where="post", label=n,
                         color=plt.cm.tab10(k % 10))
        axes[1].set_yscale("log")
        axes[1].set_xlabel("metamerism index M_t (dE00)")
        axes[1].set_ylabel("pairs per bin")
        axes[1].legend(fontsize=7, ncol=2)
        axes[1].grid(alpha=0.3)
        fig.tight_layout()
        body.append(figure_html(fig, "Metamerism index of the matching table pairs, per test illuminant."))
    body.append(pairs_html(r, pairs["top"], "Pairs that separate most, over the whole table"))
    lo, hi = pairs.get("typical_min"), pairs.get("typical_max")
    if lo and hi:
        box_text = ", ".join(f"{n} {a:g}-{b:g}" for n, a, b in zip(PARAM_NAMES, lo, hi))
        body.append(pairs_html(r, pairs.get("top_typical", []),
                               f"Pairs that separate most, both tones in typical skin ({box_text})"))
    body.append(notes_html(sets))
    return "Illuminant metamerism report", body


CSS = """body{font-family:sans-serif;max-width:1420px;margin:1em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1em 0;font-size:0.9em}
th,td{border:1px solid #bbb;padding:3px 8px;text-align:right}th{background:#eee}
td:first-child,th:first-child{text-align:left}figure{margin:1em 0}img{max-width:100%}
figcaption{font-size:0.9em;color:#555}code{background:#f4f4f4;padding:0 3px}"""


def main(argv):
    if len(argv) != 3:
        print("usage: render_report.py REPORT.json OUT.html", file=sys.stderr)
        return 2
    with open(argv[1], encoding="utf-8") as f:
        report = json.load(f)
    kind = report.get("kind")
    renderers = {"gamut": render_gamut, "similarity": render_similarity, "metamerism": render_metamerism}
    if kind not in renderers:
        print(f"render_report.py: {argv[1]}: unknown report kind {kind!r}", file=sys.stderr)
        return 1
    title, body = renderers[kind](report)
    timing = report.get("timing_s", {}).get("compute")
    footer = (f"<p><small>Numbers: <code>{esc(argv[1].split('/')[-1])}</code> beside this page. "
              f"Computed in {num(timing)} s by skinspace; figures by matplotlib {esc(matplotlib.__version__)}."
              "</small></p>")
    page = (f"<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>{esc(title)}</title>"
            f"<style>{CSS}</style></head><body>{''.join(body)}{footer}</body></html>\n")
    with open(argv[2], "w", encoding="utf-8") as f:
        f.write(page)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except Exception as e:  # a clear one-line reason, not a traceback
        print(f"render_report.py: error: {type(e).__name__}: {e}", file=sys.stderr)
        sys.exit(1)
