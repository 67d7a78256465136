// SIGINT and SIGTERM as a request to stop: a long command checks Interrupted() at each
// frame or cell and unwinds with InterruptedError, so that its staging directory and
// temporaries are removed on the way out (core/output_files.h) and main() prints
// `interrupted` and exits 130. A second SIGINT ends the process at once (exit 130).
#pragma once

#include <stdexcept>

namespace semloc {

class InterruptedError : public std::runtime_error {
 public:
  InterruptedError() : std::runtime_error("interrupted") {}
};

// Installs the handlers (main() does, once).
void InstallInterruptHandlers();
// True once SIGINT or SIGTERM arrived.
bool Interrupted();
// Throws InterruptedError when Interrupted().
void ThrowIfInterrupted();

}  // namespace semloc
