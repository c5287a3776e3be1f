"""Reading and writing what scenefam keeps on disk: landscape files, BoB image databases, atomic result files."""
