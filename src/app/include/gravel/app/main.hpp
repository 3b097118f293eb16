// app: the `gravel` command line. Thin: parses arguments and hands over to sim/.
#pragma once

namespace gravel::app {

/// The whole program; returns the process exit status.
int main(int argc, char** argv);

}  // namespace gravel::app
