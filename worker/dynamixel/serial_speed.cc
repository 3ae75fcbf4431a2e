#include "worker/dynamixel/serial_speed.h"

#if defined(__linux__) && __has_include(<asm/termbits.h>)
#include <asm/ioctls.h>
#include <asm/termbits.h>
#include <sys/ioctl.h>
#endif

namespace simloid::dynamixel {

bool SetCustomBaud(int fd, int baud) {
#if defined(__linux__) && defined(BOTHER) && defined(TCGETS2)
  struct termios2 tio {};
  if (ioctl(fd, TCGETS2, &tio) != 0) return false;
  tio.c_cflag &= ~static_cast<tcflag_t>(CBAUD);
  tio.c_cflag |= BOTHER;
  tio.c_ispeed = static_cast<speed_t>(baud);
  tio.c_ospeed = static_cast<speed_t>(baud);
  if (ioctl(fd, TCSETS2, &tio) != 0) return false;
  // A driver may round; read back what it took.
  if (ioctl(fd, TCGETS2, &tio) != 0) return false;
  return static_cast<int>(tio.c_ospeed) == baud;
#else
  (void)fd;
  (void)baud;
  return false;
#endif
}

}  // namespace simloid::dynamixel
