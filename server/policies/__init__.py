"""Starting policies shipped with the server (data files)."""
