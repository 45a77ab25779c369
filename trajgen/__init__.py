"""trajgen package."""
