"""ros2 run entry points for MRPoS's robot side; the code is the mrpos distribution's."""
