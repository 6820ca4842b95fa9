"""The ``roadprofile`` command line, in layers.

- `parser`: the subcommands and their options (shared option groups defined once);
  `options`: their names, choices and defaults, from the library's constants;
- `inputs`: reading files, standard input, channels, tracks and units;
- one module per command (`analyze` for analyze and report, `synth`, `classify`, `iri`,
  `smoothness`, `certify`, `ride`, `survey`): options in, the library's or the application's
  result computed once, a view of it out (`roadprofile.app.text`, `roadprofile.app.documents`,
  `roadprofile.app.report`);
- `run`: `main`, the exit status (`status.ExitStatus`) and the one line of an error, worded
  with the options (`wording`).
"""

from roadprofile.app.cli.options import SYNTHETIC_DX_M
from roadprofile.app.cli.parser import build_parser
from roadprofile.app.cli.run import main
from roadprofile.app.cli.status import ExitStatus
from roadprofile.app.cli.wording import option_wording

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_INTERNAL",
    "EXIT_OK",
    "EXIT_SOME_FAILED",
    "SYNTHETIC_DX_M",
    "ExitStatus",
    "build_parser",
    "main",
    "option_wording",
]

# the codes by their former names
EXIT_OK = ExitStatus.OK
EXIT_INTERNAL = ExitStatus.INTERNAL
EXIT_BAD_INPUT = ExitStatus.BAD_INPUT
EXIT_SOME_FAILED = ExitStatus.SOME_FAILED
