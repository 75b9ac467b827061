# Hardware abstraction (CAN bus, clock) and its backends arrive with the bus firmware (issue 4).
# Nothing is built here yet; the directory exists so the layout is fixed from the start.
