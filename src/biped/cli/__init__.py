"""The ``biped`` command-line tool: thin wrappers that parse options, call the library, print."""
