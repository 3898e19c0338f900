"""The λ(t) table the planner writes (`plan ... --out lambda.csv`), and the
two ways a master turns it into FMU inputs. Shared by the master scripts in
this folder; tests/masters/support.rs does the same operations in Rust, in the
same order, so both sides feed the FMU the very same doubles.

- value_at(t): fmpy's `Input.interpolate` for a continuous input (fmpy 0.3.32,
  simulation.py): left `searchsorted`, hold before the first and after the
  last sample, else w0 = (t1 - t)/(t1 - t0), w1 = 1 - w0, v = w0 v0 + w1 v1.
  (The planner's times are strictly increasing, so fmpy's event branch for
  repeated times never applies.)
- rate_at(t): the slope of the segment [t_k, t_k+1) holding t (the right
  derivative at a via point, like planner::Plan::lambda_rate_at), 0 outside.
"""

import bisect
import csv


def read(path):
    """(names, times, rows): the column names after `time`, the times, and one
    list of values per row. Numbers are parsed with float(), which reads the
    planner's shortest round-trip representation back bit for bit."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = [h.strip() for h in next(reader)]
        if header[0] != "time":
            raise SystemExit(f"{path}: first column is {header[0]!r}, expected 'time'")
        times, rows = [], []
        for line in reader:
            if not line:
                continue
            times.append(float(line[0]))
            rows.append([float(x) for x in line[1:]])
    return header[1:], times, rows


def value_at(times, rows, t):
    i0 = bisect.bisect_left(times, t)
    if i0 == 0:
        return list(rows[0])
    if i0 == len(times):
        return list(rows[-1])
    t0, t1 = times[i0 - 1], times[i0]
    w0 = (t1 - t) / (t1 - t0)
    w1 = 1 - w0
    return [w0 * a + w1 * b for a, b in zip(rows[i0 - 1], rows[i0])]


def rate_at(times, rows, t):
    n = len(times)
    if n < 2 or t < times[0] or t >= times[-1]:
        return [0.0] * len(rows[0])
    k = bisect.bisect_right(times, t) - 1
    k = min(max(k, 0), n - 2)
    dt = times[k + 1] - times[k]
    return [(b - a) / dt for a, b in zip(rows[k], rows[k + 1])]


def parse_start_values(pairs):
    """NAME=VALUE arguments -> dict of floats."""
    out = {}
    for p in pairs:
        name, _, value = p.partition("=")
        out[name] = float(value)
    return out


def write_rows(path, header, rows):
    """CSV with repr() floats (round-trip exact)."""
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(repr(float(x)) for x in r) + "\n")
