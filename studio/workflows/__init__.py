"""Workflows: what a user asks for, built on the stages (solve, sweep, batch, check, re-render).

Above every stage, below the API. The uncertainty engine receives the functions it runs from
here instead of importing them.
"""
