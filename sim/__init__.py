"""scenefam's simulation side: rendering worlds, survey files, agents, experiments, the CLI."""
