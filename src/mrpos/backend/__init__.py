"""MRPoS backend: event-sourced MR-labels and MR-beacons in the image-target frame."""

__version__ = "0.1.0"
