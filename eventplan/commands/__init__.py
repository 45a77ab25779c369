"""The ``eventplan`` subcommands, one module each, thin over the libraries they wrap."""
