"""Reading and writing what scenefam keeps on disk: survey files, BoB image databases, atomic result files."""
