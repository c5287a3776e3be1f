"""Agents: the tracker on a surveyed landscape, and the live run in a simulated room."""
