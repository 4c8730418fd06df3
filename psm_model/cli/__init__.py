"""Command-line tools: one module per command, each with get_argument_parser() and main(argv)."""
