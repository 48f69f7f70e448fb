"""The main window's panels, one idea per module."""
