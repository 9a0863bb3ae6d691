"""walking package."""
