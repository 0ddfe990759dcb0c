"""The paper's printed numbers, held once (flipwalker.paper): found by name, in SI, read by the presets."""

import math

import pytest

from flipwalker import paper
from flipwalker.design import transport
from flipwalker.design.params import MODEL_L, MODEL_S


def test_table_2_rows_are_found_by_name_and_agree_with_section_iv_c():
    for mode in ("flipping", "driving"):
        row = paper.table_2("FlipWalker", mode)
        assert row.cot_low == row.cot_high == paper.COT[mode].value  # the two places the paper prints it
        assert transport.PAPER_COT[mode] == paper.COT[mode].value
    assert paper.table_2("GOAT", "rolling").cot_low < paper.table_2("GOAT", "driving").cot_low
    assert all(p.cot_low <= p.cot_high for p in paper.TABLE_2)
    with pytest.raises(KeyError, match="no Table 2 row 'Spot'.*rows: ANYmal"):
        paper.table_2("Spot")


def test_printed_numbers_convert_to_si_by_their_unit():
    assert paper.Printed(173.5, "mm", "").si == 0.1735 and paper.Printed(777.78, "g", "").si == 0.77778
    assert paper.SERVO_ROM.si == pytest.approx(1.5 * math.pi)
    with pytest.raises(KeyError):
        paper.Printed(1.0, "furlong", "").si


@pytest.mark.parametrize("design, key", [(MODEL_S, "S"), (MODEL_L, "L")])
def test_the_presets_are_table_1(design, key):
    t = paper.TABLE_1[key]
    assert (design.segment_length, design.leg_length, design.servo_offset, design.mass) == (
        t["length"].si, t["L"].si, t["d"].si, t["weight"].si)
    assert design.trial.h_trial == t["h_trial"].si and design.trial.drive_speed_bl_per_s == t["drive_speed"].si


def test_each_printed_number_is_typed_once_in_the_source():
    # the presets, the model and the report read them from flipwalker.paper (a docstring may name a table)
    from pathlib import Path

    src = Path(paper.__file__).parent
    for number in ("16.98", "3.27", "2.58", "153.5", "777.78", "708.43", "173.5", "143.5", "26.8", "138.7"):
        where = [str(p.relative_to(src)) for p in src.rglob("*") if p.suffix in (".py", ".js", ".html")
                 and number in p.read_text()]
        assert where == ["paper.py"], (number, where)
