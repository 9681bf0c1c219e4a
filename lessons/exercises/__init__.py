"""Your exercise files (lesson1.py … lesson10.py). A package only so that pytest can tell
``lessons/exercises/test_exercises.py`` from ``tests/test_exercises.py`` when both are collected."""
