"""The progress bar (tqdm): drawn on a terminal, silent when stderr is piped."""

import io

from roadprofile.app.progress import bar, is_terminal


class FakeTerminal(io.StringIO):
    """A text stream that says it is a terminal."""

    def isatty(self):
        return True


class ClosedStream(io.StringIO):
    def isatty(self):
        raise ValueError("I/O operation on closed file")


def test_the_bar_is_silent_when_stderr_is_not_a_terminal(capsys):
    items = [3, 1, 2]
    assert list(bar(items, "work")) == items
    assert list(bar(iter(items), "work")) == items  # no len: counted as it goes
    assert capsys.readouterr() == ("", "")


def test_the_bar_draws_its_label_and_counts_on_a_terminal():
    stream = FakeTerminal()
    seen = list(bar(["a.csv", "b.csv"], "reading", stream=stream, describe=str.upper))
    assert seen == ["a.csv", "b.csv"]
    text = stream.getvalue()
    assert "reading" in text
    assert "2/2" in text
    assert "\r" in text  # redrawn in place


def test_enabled_false_silences_a_terminal_and_true_draws_on_a_pipe():
    terminal, pipe = FakeTerminal(), io.StringIO()
    list(bar([1], "x", stream=terminal, enabled=False))
    list(bar([1], "x", stream=pipe, enabled=True))
    assert terminal.getvalue() == ""
    assert "1/1" in pipe.getvalue()


def test_a_stream_whose_isatty_fails_counts_as_no_terminal():
    stream = ClosedStream()
    assert not is_terminal(stream)
    assert not is_terminal(object())
    list(bar([1, 2], "x", stream=stream))
    assert stream.getvalue() == ""


def test_the_bar_does_not_swallow_an_error_of_the_work():
    def failing():
        yield 1
        raise RuntimeError("boom")

    stream = FakeTerminal()
    try:
        list(bar(failing(), "x", stream=stream))
    except RuntimeError as exc:
        assert str(exc) == "boom"
    else:
        raise AssertionError("the error was swallowed")
