"""The wire: protocol frames, transports (serial, pty), emulated boards, the PC program."""
