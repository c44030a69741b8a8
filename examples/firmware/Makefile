# Builds field.ino for an Arduino Uno (ATmega328P) with Debian's arduino-mk, gcc-avr
# and arduino-core-avr (.ci/setup-debian installs them). field.h comes first:
#   field-plan --header field.h && make
# tests/0090-firmware.sh builds a copy of this folder the same way.
# field_controller.h links to lib/magnetic/, where the simulator finds it too.
BOARD_TAG = uno
ARDUINO_DIR = /usr/share/arduino
CXXFLAGS_STD = -std=gnu++11
# Debian's core 1.8.7 needs DECIMAL_DIG, which avr-gcc 5.4's <float.h> defines for C only
CPPFLAGS += -DDECIMAL_DIG=__DECIMAL_DIG__
include /usr/share/arduino/Arduino.mk
