"""Multi-robot formation control of car-like robots with bounded potential-function laws."""
