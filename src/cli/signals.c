/* SIGINT / SIGTERM: stop the workers at the next block, remove temporary output files
 * at once (async-signal-safe), and let the command exit with status 1 and no output. A
 * second signal exits immediately. */
#include "cli/cli.h"

#include "core/temp_file.h"
#include "vw_volume.h"

#include <signal.h>
#include <string.h>
#include <unistd.h>

volatile sig_atomic_t vw_cli_interrupted = 0;

static void vw__on_signal(int sig) {
    vw_volume_remove_temporaries();
    vw_temp_remove_all();
    if (vw_cli_interrupted) _exit(1);
    vw_cli_interrupted = sig;
}

void vw_cli_install_signals(void) {
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = vw__on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}
