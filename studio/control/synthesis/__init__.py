"""Synthesis from goals: the outer search, the inner cone program, each model's conditions, outcomes."""
