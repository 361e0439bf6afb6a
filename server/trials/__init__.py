"""Trial configs shipped with the server (data files)."""
