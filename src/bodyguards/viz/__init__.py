"""Figures of missions."""
