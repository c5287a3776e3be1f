"""scenefam's simulation side: rendering worlds, landscape files, agents, experiments, the CLI."""
