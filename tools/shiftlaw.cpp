// shiftlaw: learned control policies -> tiny, verified hardware controllers.
// Exit status: 0 success, 1 a check failed, 2 bad input or usage, 3 an internal error.
#include "tools/app.h"

int main(int argc, char** argv) {
  return shiftlaw::tools::runCli(argc, argv);
}
