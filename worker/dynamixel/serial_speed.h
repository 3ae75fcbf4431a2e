#pragma once
// Setting a serial line's speed. Its own file because <asm/termbits.h> (termios2, BOTHER) and
// glibc's <termios.h> define the same names and cannot share a translation unit.
namespace simloid::dynamixel {

// Sets a non-standard rate (e.g. the AX-12's 117647 or 250000 baud) through termios2/BOTHER,
// after the rest of the line is configured. False where Linux lacks it or the driver refuses.
bool SetCustomBaud(int fd, int baud);

}  // namespace simloid::dynamixel
