"""The link between the console and a real robot's controller: the ``RobotBackend`` interface,
the wire protocol, its serial and TCP transports, and the controller emulator.

It depends on ``sim`` only, never on ``server``. Its modules arrive with the hardware-bridge
issue; the package exists now so that the distribution's layout is fixed from the start.
"""
