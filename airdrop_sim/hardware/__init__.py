"""Emulated flight hardware: winch (motor, capstan, potentiometer), its drive box, the
line-load simulator and the left/right steering pair (seed 002 section 4.3.2)."""
from .drive_box import (DriveBoxParams, DriveOutput, DriveState, drive_initial_state,
                        drive_step)
from .line_load import LineLoadParams, line_tension_n
from .steering import (SteeringOutput, SteeringParams, SteeringState,
                       steering_initial_state, steering_step)
from .winch import (WinchOutput, WinchParams, WinchState, read_potentiometer_m,
                    winch_initial_state, winch_step)

__all__ = ['DriveBoxParams', 'DriveOutput', 'DriveState', 'drive_initial_state', 'drive_step',
           'LineLoadParams', 'line_tension_n',
           'SteeringOutput', 'SteeringParams', 'SteeringState', 'steering_initial_state',
           'steering_step',
           'WinchOutput', 'WinchParams', 'WinchState', 'read_potentiometer_m',
           'winch_initial_state', 'winch_step']
