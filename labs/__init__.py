"""The labs: textbook systems declared on the engine, and the ``dynlab`` tool."""
