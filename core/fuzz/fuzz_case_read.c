/* libFuzzer target of the case reader (`make fuzz`; docs/validation.md, "Reliability").
 *
 * Each input is written to one temporary file and read by sph2d_case_read, as `sph2d run`
 * reads a case: it must end in a case or in an error with a message naming the file, never
 * in a crash, a sanitizer report, a leak or a hang (libFuzzer's -timeout).  Built with clang's
 * -fsanitize=fuzzer,address,undefined over the reader's sources; HDF5 itself is not
 * instrumented, but a crash inside it is caught all the same. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sph2d/sph2d.h"

static char g_path[4096];

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    const char *dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : getenv("TMPDIR");
    snprintf(g_path, sizeof g_path, "%s/sph2d-fuzz-XXXXXX", dir ? dir : "/tmp");
    int fd = mkstemp(g_path);
    if (fd < 0) {
        perror("fuzz_case_read: mkstemp");
        exit(1);
    }
    close(fd);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    FILE *f = fopen(g_path, "wb");
    if (f == NULL || fwrite(data, 1, size, f) != size || fclose(f) != 0) {
        perror(g_path);
        abort(); /* the machine's fault, not the input's: stop rather than report nonsense */
    }
    sph2d_case c;
    sph2d_error e = {0};
    int rc = sph2d_case_read(g_path, &c, &e);
    if (rc == SPH2D_OK) {
        sph2d_case_free(&c);
        return 0;
    }
    /* an error is a finding unless it is a bad input with a message naming the file */
    if (rc != SPH2D_ERR_INPUT || strstr(e.message, g_path) == NULL || strchr(e.message, '\n')) {
        fprintf(stderr, "fuzz_case_read: status %d, message \"%s\"\n", rc, e.message);
        abort();
    }
    return 0;
}
