"""One module per CLI subcommand; each defines `register(subparsers)` that adds its parser
and sets `func` to a callable taking the parsed arguments and returning an exit code."""
