"""Property tests of the airfoil readers and the angle-of-attack wrap.

Random valid tables are written (CSV; C81 in the free layout, with and without classic continuation lines),
read back and compared number for number: every value is written with ``repr`` and so must come back
bit-identical. Random damage to a valid file, and arbitrary bytes, must give :class:`AirfoilError` (the
documented error, naming the file) or a valid table: never another exception.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from rotortrim import limits
from rotortrim.airfoils import AirfoilError, AirfoilTable, pack_tables, read_c81, read_csv, wrap_alpha_rad
from rotortrim.model.airfoil_lookup import airfoil_coefficients

# every coefficient within its physical range (rotortrim.limits.AIRFOIL; a table beyond it is refused)
COEFFICIENTS = {c: st.floats(limits.AIRFOIL[f"airfoil.{c}"].lo, limits.AIRFOIL[f"airfoil.{c}"].hi,
                             allow_nan=False, allow_infinity=False) for c in ("cl", "cd", "cm")}


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("airfoil_properties")


_counter = iter(range(10**9))


def _file(folder: Path, suffix: str, content: str | bytes) -> Path:
    """A fresh file per example (the readers cache nothing, but a name per example keeps failures apart)."""
    path = folder / f"t{next(_counter)}{suffix}"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    return path


@st.composite
def alphas(draw, max_inner: int = 8) -> np.ndarray:
    """Strictly increasing breakpoints [deg] from -180 to +180 (the readers require the full circle)."""
    inner = draw(st.lists(st.floats(-179.999, 179.999, allow_nan=False), max_size=max_inner, unique=True))
    return np.array([-180.0, *sorted(inner), 180.0])


@st.composite
def machs(draw, max_size: int = 4) -> np.ndarray:
    values = draw(st.lists(st.floats(0.0, 2.0, allow_nan=False), min_size=1, max_size=max_size, unique=True))
    return np.array(sorted(values))


def _periodic(values: np.ndarray) -> np.ndarray:
    """Same value at -180 and +180 deg (else the table warns that the wrapped lookup jumps)."""
    values = values.copy()
    values[-1] = values[0]
    return values


@st.composite
def csv_tables(draw):
    alpha = draw(alphas())
    n = alpha.size
    coefs = {c: _periodic(np.array(draw(st.lists(COEFFICIENTS[c], min_size=n, max_size=n))))
             for c in ("cl", "cd", "cm")}
    order = draw(st.permutations(["alpha_deg", "cl", "cd", "cm", "note"]))
    return alpha, coefs, order


def _csv_text(alpha, coefs, order, *, header_case=str.lower, comments=True) -> str:
    cols = {"alpha_deg": alpha, **coefs}
    lines = ["# written by a property test", ""] if comments else []
    lines.append(",".join(header_case(c) for c in order))
    for i in range(alpha.size):
        lines.append(",".join(repr(float(cols[c][i])) if c != "note" else "x" for c in order))
        if comments and i == 0:
            lines += ["", "  # a comment inside the data"]
    return "\n".join(lines) + "\n"


@given(csv_tables(), st.sampled_from([str.lower, str.upper, str.title]), st.booleans())
def test_csv_round_trip(folder, table, header_case, comments):
    alpha, coefs, order = table
    path = _file(folder, ".csv", _csv_text(alpha, coefs, order, header_case=header_case, comments=comments))
    t = read_csv(path, mach=0.3)
    assert t.name == path.stem and t.source == str(path)
    for c in ("cl", "cd", "cm"):
        np.testing.assert_array_equal(getattr(t, f"{c}_alpha_deg"), alpha)  # exact: written with repr
        np.testing.assert_array_equal(getattr(t, c), coefs[c].reshape(-1, 1))
        np.testing.assert_array_equal(getattr(t, f"{c}_mach"), [0.3])


@st.composite
def c81_tables(draw):
    blocks = []
    for coef in ("cl", "cd", "cm"):
        alpha, mach = draw(alphas(max_inner=5)), draw(machs())
        values = np.array(
            draw(st.lists(st.lists(COEFFICIENTS[coef], min_size=mach.size, max_size=mach.size),
                          min_size=alpha.size, max_size=alpha.size))
        )
        blocks.append((alpha, mach, _periodic(values)))
    per_line = draw(st.integers(1, 9))  # numbers per line after the leading field; more continue
    classic_header = draw(st.booleans())
    return blocks, per_line, classic_header


def _c81_text(blocks, per_line: int, classic_header: bool) -> str:
    counts = [n for alpha, mach, _ in blocks for n in (mach.size, alpha.size)]
    label = "PROPERTY TEST"
    if classic_header:
        header = label.ljust(30) + "".join(f"{n:2d}" for n in counts)
    else:
        header = label + "   " + " ".join(str(n) for n in counts)
    lines = [header]

    def row(lead: str, numbers) -> None:
        numbers = [repr(float(v)) for v in numbers]
        chunks = [numbers[k : k + per_line] for k in range(0, len(numbers), per_line)] or [[]]
        lines.append(lead.ljust(7) + " " + " ".join(chunks[0]))
        lines.extend(" " * 7 + " " + " ".join(chunk) for chunk in chunks[1:])

    for alpha, mach, values in blocks:
        row("", mach)
        for a, v in zip(alpha, values, strict=True):
            # the alpha sits in the leading field: it must not be blank, so a continuation is never mistaken
            lines.append(repr(float(a)) + " " + " ".join(repr(float(x)) for x in v[:per_line]))
            rest = [repr(float(x)) for x in v[per_line:]]
            for k in range(0, len(rest), per_line):
                lines.append(" " * 7 + " " + " ".join(rest[k : k + per_line]))
    return "\n".join(lines) + "\n"


@given(c81_tables())
def test_c81_round_trip(folder, table):
    blocks, per_line, classic_header = table
    path = _file(folder, ".c81", _c81_text(blocks, per_line, classic_header))
    t = read_c81(path)
    for c, (alpha, mach, values) in zip(("cl", "cd", "cm"), blocks, strict=True):
        np.testing.assert_array_equal(getattr(t, f"{c}_alpha_deg"), alpha)
        np.testing.assert_array_equal(getattr(t, f"{c}_mach"), mach)
        np.testing.assert_array_equal(getattr(t, c), values)


# ------------------------------------------------------------------------------------------- malformed


def _read_or_airfoil_error(reader, path: Path) -> AirfoilTable | None:
    """The documented contract: a table, or AirfoilError naming the file; any other exception fails."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the periodicity warning of a damaged but valid table
        try:
            t = reader(path)
        except AirfoilError as exc:
            assert str(exc).startswith(str(path)), str(exc)
            assert exc.path == str(path)
            return None
    assert isinstance(t, AirfoilTable)
    return t


MUTATIONS = st.sampled_from(["delete_line", "duplicate_line", "swap_lines", "replace_token", "truncate", "insert"])
JUNK = st.sampled_from(["nan", "inf", "-inf", "abc", "1e999", "", ",", "1.2.3", "--1", "0x10", "1,2", "\x00", "é", '"'])


def _mutate(data, text: str) -> str:
    lines = text.splitlines()
    kind = data.draw(MUTATIONS)
    i = data.draw(st.integers(0, len(lines) - 1))
    if kind == "delete_line":
        del lines[i]
    elif kind == "duplicate_line":
        lines.insert(i, lines[i])
    elif kind == "swap_lines":
        j = data.draw(st.integers(0, len(lines) - 1))
        lines[i], lines[j] = lines[j], lines[i]
    elif kind == "replace_token":
        tokens = lines[i].replace(",", " , ").split(" ")
        k = data.draw(st.integers(0, len(tokens) - 1))
        tokens[k] = data.draw(JUNK)
        lines[i] = " ".join(tokens).replace(" , ", ",")
    elif kind == "truncate":
        return text[: data.draw(st.integers(0, len(text)))]
    else:
        lines.insert(i, data.draw(st.one_of(JUNK, st.text(max_size=40))))
    return "\n".join(lines) + "\n"


@given(csv_tables(), st.data())
def test_damaged_csv_gives_airfoil_error(folder, table, data):
    alpha, coefs, order = table
    text = _mutate(data, _csv_text(alpha, coefs, order))
    _read_or_airfoil_error(read_csv, _file(folder, ".csv", text))


@given(c81_tables(), st.data())
def test_damaged_c81_gives_airfoil_error(folder, table, data):
    text = _mutate(data, _c81_text(*table))
    _read_or_airfoil_error(read_c81, _file(folder, ".c81", text))


@given(st.binary(max_size=300))
def test_arbitrary_bytes_give_airfoil_error(folder, content):
    _read_or_airfoil_error(read_csv, _file(folder, ".csv", content))
    _read_or_airfoil_error(read_c81, _file(folder, ".c81", content))


def test_missing_file_gives_airfoil_error(folder):
    for reader, suffix in ((read_csv, ".csv"), (read_c81, ".c81")):
        with pytest.raises(AirfoilError, match="file not found"):
            reader(folder / f"absent{suffix}")


# ------------------------------------------------------------------------------------------- wrap

ANGLE = st.floats(-1e4, 1e4, allow_nan=False, allow_infinity=False)


@given(ANGLE)
def test_wrap_lands_in_the_half_open_circle_a_whole_number_of_turns_away(a):
    w = float(wrap_alpha_rad(a))
    assert -math.pi <= w < math.pi
    turns = (a - w) / (2 * math.pi)
    # a - w is computed in floating point: k turns within a few ulps of |a| (1e4 rad: ~1e-12 rad)
    assert abs(turns - round(turns)) * 2 * math.pi <= 8 * math.ulp(max(abs(a), math.pi))
    if -math.pi <= a < math.pi:
        assert w == a  # in range: returned unchanged, bit for bit


@given(st.lists(ANGLE, min_size=1, max_size=20))
def test_wrap_is_elementwise_and_idempotent(values):
    a = np.array(values)
    w = wrap_alpha_rad(a)
    assert w.shape == a.shape
    np.testing.assert_array_equal(w, [float(wrap_alpha_rad(x)) for x in values])
    np.testing.assert_array_equal(wrap_alpha_rad(w), w)


@pytest.fixture(scope="module")
def packed_naca0012():
    from rotortrim.airfoils import load_airfoil

    return pack_tables([load_airfoil("naca0012")])


@given(ANGLE, st.floats(0.0, 0.9))
def test_lookup_wraps_as_wrap_alpha_rad(packed_naca0012, a, mach):
    """The lookup's own wrap gives the angle ``wrap_alpha_rad`` gives: the lookup's Python source returns
    identical coefficients at ``a`` and at ``wrap_alpha_rad(a)``, bit for bit. The compiled kernel is built
    with fastmath "contract" (fused multiply-add), so there the wrapped angle may differ by an ulp of ``a``:
    for |a| <= 1e4 rad that is 2e-12 rad, times a table slope of order 10 per rad: 1e-10 at most."""
    grid, data = packed_naca0012
    w = float(wrap_alpha_rad(a))
    lookup = airfoil_coefficients.py_func
    assert lookup(data, grid, 0, a, mach) == lookup(data, grid, 0, w, mach)
    np.testing.assert_allclose(
        airfoil_coefficients(data, grid, 0, a, mach), airfoil_coefficients(data, grid, 0, w, mach), rtol=0, atol=1e-10
    )
