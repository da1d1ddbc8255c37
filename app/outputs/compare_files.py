"""``l1arm compare``'s outputs: the table for people, and inside ``--out`` compare.csv and compare.png.

compare.csv has one row per controller with the metrics flattened as sweeps write them
(``rms_error.q1``, ``delay.seconds``); the figure overlays q − qd and u_T per joint, one colour per
controller. Both are written whole, only inside the folder (``output_path``, ``write_atomic``).
"""

from __future__ import annotations

from pathlib import Path

from app.sim import RunResult

from .atomic import output_path, write_text_atomic
from .sweep_files import to_csv

CSV_STEM, FIGURE_STEM = "compare", "compare"


def _cell(x, spec: str, missing: str = "—") -> str:
    return missing if x is None else format(x, spec)


def _max(values: list) -> float | None:
    """The largest entry; None (JSON's null, a non-finite value) if any entry is None or there are none."""
    return None if not values or any(v is None for v in values) else max(values)


def _status(row: dict) -> str:
    if row["status"] == "diverged":
        return f"diverged {_cell(row['diverged_at'], '.3f')} s"
    return row["status"]


def _columns(rows: list[dict]) -> list[tuple[str, str, int, list[str]]]:
    """(group, column, width, cells) of the table, per joint where the metric is per joint."""
    n = len(rows[0]["rms_error"])
    joints = [f"q{j + 1}" for j in range(n)]

    def per_joint(group: str, key: str, spec: str, width: int, missing: str = "—"):
        cols = [(group if j == 0 else "", joints[j], width, [_cell(r[key][j], spec, missing) for r in rows])
                for j in range(n)]
        return cols + [("", "max", width, [_cell(_max(r[key]), spec, missing) for r in rows])]

    cols = [("", "controller", 17, [r["controller"] for r in rows]),
            ("", "status", 17, [_status(r) for r in rows])]
    cols += per_joint("RMS q − qd [rad]", "rms_error", ".2e", 9)
    cols.append(("max |u_T|", "[N m]", 10, [_cell(_max(r["max_abs_u_total"]), ".4g") for r in rows]))
    cols += per_joint("RMS du_T/dt [N m/s]", "u_total_rate_rms", ".3e", 10)
    if all("settling_time" in r for r in rows):
        cols += per_joint("2 % settling [s]", "settling_time", ".3f", 7, "never")
    cols.append(("wall", "[s]", 7, [f"{r['wall_time']:.2f}" for r in rows]))
    return cols


def format_table(rows: list[dict]) -> str:
    """The comparison for people: a title, a two-line header and one line per controller."""
    cols = _columns(rows)
    first = rows[0]
    title = (f"{first['scenario']} on {first['robot']}: {len(rows)} controllers, "
             f"{max(r['sim_time'] for r in rows):.2f} s simulated at most")
    names = "".join(f"{name:<{width}}" for _, name, width, _ in cols).rstrip()
    lines = [title, _group_line(cols), names, "-" * len(names)]
    lines += ["".join(f"{cells[k]:<{width}}" for _, _, width, cells in cols).rstrip() for k in range(len(rows))]
    if any(r["status"] != "ok" for r in rows):
        lines.append("(a diverged run's figures cover only its run up to the divergence: not comparable with the others)")
    return "\n".join(lines)


def _group_line(cols) -> str:
    """The group titles, each starting over its first column."""
    line, pos = "", 0
    for group, _, width, _ in cols:
        if group:
            line = line.ljust(pos) + group
        pos += width
    return line


def write_compare(rows: list[dict], results: list[RunResult], out_dir: Path) -> list[Path]:
    """compare.csv and compare.png inside ``out_dir`` (checked already with ``check_out_dir``)."""
    from .figures import plot_compare  # matplotlib only when files are asked for

    csv_path = write_text_atomic(output_path(out_dir, CSV_STEM, ".csv"), to_csv(rows))
    fig_path = plot_compare(results, output_path(out_dir, FIGURE_STEM, ".png"))
    return [csv_path, fig_path]

