"""The subcommands of ``clarc`` (see :mod:`clarc.cli`)."""
