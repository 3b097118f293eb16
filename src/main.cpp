#include "gravel/app/main.hpp"

int main(int argc, char** argv) {
  return gravel::app::main(argc, argv);
}
