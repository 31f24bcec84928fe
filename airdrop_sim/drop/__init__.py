"""A whole drop in one process: 9-DoF dynamics, sensors, navigation, guidance, master
controller and the emulated steering hardware, each at its own rate, no DDS."""
