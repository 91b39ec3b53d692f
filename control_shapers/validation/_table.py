"""The one formatting of the package's text tables (the comparison of
shapers, the Monte Carlo percentiles): names cut to their column, numbers
in a bounded width, repeated names numbered, percentile headers told
apart, and columns wrapped into blocks that fit a line width.

Widths are counted in characters (``len``); a name's control characters
are shown as spaces so that a row stays on one line.
"""

ELLIPSIS = "..."


def unique_names(names):
    """`names` with a repeated one numbered: the second ``'ZV'`` is
    ``'ZV (2)'``, the third ``'ZV (3)'`` (skipping numbers taken)."""
    out, seen = [], set()
    for name in names:
        base, n = name, 2
        while name in seen:
            name, n = f"{base} ({n})", n + 1
        seen.add(name)
        out.append(name)
    return out


def clean(text):
    """`text` on one line: every non-printable character a space."""
    return "".join(c if c.isprintable() else " " for c in str(text))


def fit(text, width):
    """`text` (cleaned) cut to `width` characters, ending in
    :data:`ELLIPSIS` when cut."""
    text = clean(text)
    if len(text) <= width:
        return text
    if width <= len(ELLIPSIS):
        return text[:width]
    return text[:width - len(ELLIPSIS)] + ELLIPSIS


def _compact(text):
    """An exponent without its ``+`` and leading zeros (``1e+07`` ->
    ``1e7``, ``1e-09`` -> ``1e-9``)."""
    if "e" not in text:
        return text
    mantissa, exponent = text.split("e")
    sign = "-" if exponent.startswith("-") else ""
    return f"{mantissa}e{sign}{exponent.lstrip('+-').lstrip('0') or '0'}"


def number(value, width, decimals=None, digits=4, style="g"):
    """`value` in at most `width` (>= 7) characters.

    With `decimals`, fixed point when it fits and shows at least two
    significant digits (or the value is zero); otherwise `digits`
    significant digits in `style`: ``'g'`` with a compact exponent
    (``1e7``, ``1e-9``), or ``'e'``, fewer digits (and a compact exponent)
    until it fits.
    """
    value = float(value)
    if decimals is not None:
        text = f"{value:.{decimals}f}"
        if len(text) <= width and (value == 0 or not abs(value) < 10.0 ** (
                1 - decimals)):
            return text
    for p in range(digits, 0, -1):
        precision = p - 1 if style == "e" else p
        text = f"{value:.{precision}{style}}"
        # 'g' always with a compact exponent; 'e' (a column of one form)
        # only when needed.
        for candidate in (text, _compact(text))[style == "g":]:
            # Rounded up past the largest float, it would read back inf.
            if len(candidate) <= width and (
                    abs(float(candidate)) < float("inf") or not abs(
                        value) < float("inf")):
                return candidate
    # One digit, cut rather than rounded (-1.7e308 -> -1e308).
    mantissa, exponent = f"{value:.16e}".split("e")
    return _compact(f"{mantissa[:2 if value < 0 else 1]}e{exponent}")


def _level(q, digits=None):
    text = repr(float(q)) if digits is None else format(float(q),
                                                        f".{digits}g")
    return text[:-2] if text.endswith(".0") else text


def percentile_headers(levels, width=9):
    """Headers ``p<level>``: the level as given (shortest exact form)
    when it fits `width`, else rounded to the fewest significant digits
    (at least 6) that keep the distinct levels apart."""
    exact = [_level(q) for q in levels]
    for digits in range(6, 18):
        labels = [e if len(e) < width else _level(q, digits)
                  for e, q in zip(exact, levels)]
        if _apart(labels, levels):
            break
    return ["p" + label for label in labels]


def _apart(labels, levels):
    """Whether labels differ wherever the levels do."""
    by_label = {}
    for label, q in zip(labels, levels):
        by_label.setdefault(label, set()).add(float(q))
    return all(len(qs) == 1 for qs in by_label.values())


def blocks(name_header, names, columns, width, name_min=12):
    """Lines of a table of names (left-aligned) and right-aligned
    columns ``(header, cells)``, the columns wrapped into blocks (each
    repeating the names, separated by an empty line) so that every line
    fits `width`; names longer than their column are cut with
    :data:`ELLIPSIS`.  The names' column is at least `name_min` wide
    (less only if the longest name is shorter)."""
    widths = [max(len(h), *map(len, cells)) for h, cells in columns]
    # Two spaces after the names, one between columns.
    groups, current, used = [], [], name_min + 1
    for i, w in enumerate(widths):
        if current and used + 1 + w > width:
            groups.append(current)
            current, used = [], name_min + 1
        current.append(i)
        used += 1 + w
    groups.append(current)
    widest = max(sum(widths[i] + 1 for i in g) for g in groups)
    name_width = min(max(len(name_header), *(len(clean(n)) for n in names)),
                     max(name_min, width - 1 - widest))
    lines = []
    for g in groups:
        if lines:
            lines.append("")
        rows = [(name_header, [columns[i][0] for i in g])]
        rows += [(name, [columns[i][1][r] for i in g])
                 for r, name in enumerate(names)]
        lines += ["  ".join([fit(name, name_width).ljust(name_width),
                             " ".join(c.rjust(widths[i])
                                      for c, i in zip(cells, g))])
                  for name, cells in rows]
    return lines
