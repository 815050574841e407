"""Built-in welding scenarios."""
