"""Correct solutions of the classroom exercises, written independently of primer (for the tests only)."""
