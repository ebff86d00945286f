"""What a problem is: network, timetable, parameters, generator, file I/O."""

from .errors import InstanceError
from .model import MINUTES_PER_DAY, Instance, Network, Params, Timetable, Trip
from .networks import HUBS_5, HUBS_13, hub_network

__all__ = [
    "InstanceError",
    "MINUTES_PER_DAY",
    "Instance",
    "Network",
    "Params",
    "Timetable",
    "Trip",
    "HUBS_5",
    "HUBS_13",
    "hub_network",
]
