"""The notebooks' tables: one set of cells, shown as HTML and as plain text."""

from html.parser import HTMLParser

import pytest

from scmpaper.paper.table import Column, Table


class _Cells(HTMLParser):
    def __init__(self):
        super().__init__()
        self.rows, self._in = [], False

    def handle_starttag(self, tag, attrs):
        if tag == "tr":
            self.rows.append([])
        self._in = tag in ("td", "th")
        if self._in:
            self.rows[-1].append("")

    def handle_endtag(self, tag):
        self._in = False

    def handle_data(self, data):
        if self._in:
            self.rows[-1][-1] += data


def test_html_and_text_show_the_same_cells():
    t = Table([Column("why", kind="text"), Column("M_p", "%", digits=3), Column("n", fmt=",d")],
              [["a <b> & c", 0.18394, 157003], ["", None, 5]])
    parser = _Cells()
    parser.feed(t._repr_html_())
    assert parser.rows == [["why", "M_p [%]", "n"], ["a <b> & c", "0.184", "157,003"],
                           ["", "", "5"]]
    text = str(t).splitlines()
    assert text[0].split() == ["why", "M_p", "[%]", "n"]
    assert text[1].endswith("0.184  157,003")


def test_numbers_right_and_text_left_in_html():
    html = Table(["name", "value"], [["x", 1.5]])._repr_html_()
    assert 'text-align:left;white-space:normal' in html.split("</th>")[0]
    assert 'text-align:right' in html.split("</th>")[1]


def test_a_row_of_the_wrong_length_is_refused():
    with pytest.raises(ValueError, match=r"rows\[1\] has 1 cells for 2 columns"):
        Table(["a", "b"], [[1, 2], [3]])


def test_kind_is_checked():
    with pytest.raises(ValueError, match="kind must be"):
        Column("a", kind="date")
