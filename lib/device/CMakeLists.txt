# Host side of the serial link: a serial port with timeouts (termios) and a
# request/reply client for the controller's commands.
stemcut_add_library(NAME device SOURCES src/serial_port.cc src/link_client.cc
                    PUBLIC_DEPS stemcut::controller stemcut::core)
