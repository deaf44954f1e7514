"""Embedded mission simulator: ground truth, sensing, communication, safety, metrics."""
