"""eventplan: the application layer (ARCHITECTURE.md, layer 5).

The umbrella command line and its subcommands, the demo and, as they land, the task model,
the reference controller, the scenarios and the reports. It may import every other package;
none imports it.
"""
