"""The example scripts of examples/ (they import the package `pumaftc`), run as a user runs them."""
