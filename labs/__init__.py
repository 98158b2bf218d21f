"""The labs: textbook systems declared on the engine, and the ``dynlab`` tool."""

__version__ = "0.1.0"
