"""The one writer of Markdown tables (framework/markdown_table.py), against hand-written tables."""
import pytest

from framework.markdown_table import head, row, table


def test_a_table_is_its_header_the_separator_and_its_rows():
    assert table(["preset", "ms"], [["sunset", "2.10"], ["twilight", "3.5"]]) == [
        "| preset | ms |",
        "|---|---|",
        "| sunset | 2.10 |",
        "| twilight | 3.5 |",
    ]


def test_a_table_without_rows_is_its_head():
    assert table(["a", "b", "c"], []) == ["| a | b | c |", "|---|---|---|"]


def test_alignment_left_is_written_without_a_colon_right_and_centre_with_them():
    assert head(["name", "n", "share"], align="<>^") == ["| name | n | share |", "|---|---:|:---:|"]


def test_cells_are_written_as_text_and_an_empty_one_as_one_space():
    assert row(["**total**", 100, 2.5, "", None]) == "| **total** | 100 | 2.5 | | None |"


def test_a_pipe_in_a_cell_is_escaped_so_the_cell_count_stays():
    assert row(["|a - b|", "x"]) == r"| \|a - b\| | x |"


def test_a_row_is_as_wide_as_its_header():
    with pytest.raises(ValueError, match="2 cells under a header of 3"):
        table(["a", "b", "c"], [["1", "2"]])


@pytest.mark.parametrize("align", ["<>", "<>>>", "<x>"])
def test_an_alignment_names_each_column_once_with_a_known_mark(align):
    with pytest.raises(ValueError, match="for each of 3 columns"):
        head(["a", "b", "c"], align)
