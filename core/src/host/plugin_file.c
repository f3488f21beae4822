/* A plugin file checked before the dynamic loader maps it, and loaded from the descriptor
 * that was checked.
 *
 * The dynamic loader trusts what an ELF file says about itself: it maps each PT_LOAD segment
 * at the offset and length the program headers give, whether or not the file holds those
 * bytes, and the first touch of a page past the end of the file kills the process with
 * SIGBUS.  Opening a FIFO for reading waits for a writer, and a device may act on being
 * opened.  So a plugin file is refused, with its reason, unless it is a regular file whose
 * headers, segments and section header table all lie inside it; none of these checks needs
 * more than a few reads of its headers. */
#define _GNU_SOURCE /* dl_iterate_phdr, ElfW */
#include <dlfcn.h>
#include <elf.h>
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <link.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "plugin_file.h"
#include "log.h"

/* The ELF machine of this build, to refuse another machine's object with a reason of our
 * own (dlopen's is "wrong ELF class" or "invalid ELF header").  A build for a machine not
 * listed leaves that check to dlopen. */
#if defined(__x86_64__)
#define HOST_MACHINE EM_X86_64
#elif defined(__i386__)
#define HOST_MACHINE EM_386
#elif defined(__aarch64__)
#define HOST_MACHINE EM_AARCH64
#elif defined(__arm__)
#define HOST_MACHINE EM_ARM
#elif defined(__riscv)
#define HOST_MACHINE EM_RISCV
#elif defined(__powerpc64__)
#define HOST_MACHINE EM_PPC64
#elif defined(__powerpc__)
#define HOST_MACHINE EM_PPC
#elif defined(__s390x__)
#define HOST_MACHINE EM_S390
#endif

#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define HOST_DATA ELFDATA2LSB
#else
#define HOST_DATA ELFDATA2MSB
#endif

#define HOST_CLASS (__ELF_NATIVE_CLASS == 64 ? ELFCLASS64 : ELFCLASS32)

#ifdef HOST_MACHINE
static const char *machine_name(unsigned m)
{
    switch (m) {
    case EM_X86_64: return "x86-64";
    case EM_386: return "i386";
    case EM_AARCH64: return "AArch64";
    case EM_ARM: return "ARM";
    case EM_RISCV: return "RISC-V";
    case EM_PPC64: return "PowerPC 64";
    case EM_PPC: return "PowerPC";
    case EM_S390: return "S/390";
    default: return "another machine";
    }
}
#endif

/* "not a loadable shared object: <reason>" into why; returns 1. */
__attribute__((format(printf, 3, 4))) static int bad(char *why, size_t len, const char *fmt, ...)
{
    int w = snprintf(why, len, "not a loadable shared object: ");
    if (w < 0 || (size_t)w >= len)
        return 1;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why + w, len - (size_t)w, fmt, ap);
    va_end(ap);
    return 1;
}

/* Reads n bytes at off; 0 when all were read. */
static int read_at(int fd, void *buf, size_t n, uint64_t off)
{
    char *p = buf;
    while (n > 0) {
        ssize_t got = pread(fd, p, n, (off_t)off);
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0)
            return -1;
        p += got;
        off += (uint64_t)got;
        n -= (size_t)got;
    }
    return 0;
}

/* Whether [off, off + n) reaches past `size`; *end is its end (saturated at 2^64 - 1). */
static int past_end(uint64_t off, uint64_t n, uint64_t size, uint64_t *end)
{
    *end = n > UINT64_MAX - off ? UINT64_MAX : off + n;
    return off > size || n > size - off;
}

static const char *segment_name(uint32_t type)
{
    switch (type) {
    case PT_LOAD: return "PT_LOAD";
    case PT_DYNAMIC: return "PT_DYNAMIC";
    case PT_INTERP: return "PT_INTERP";
    case PT_NOTE: return "PT_NOTE";
    case PT_TLS: return "PT_TLS";
    case PT_GNU_EH_FRAME: return "PT_GNU_EH_FRAME";
    case PT_GNU_RELRO: return "PT_GNU_RELRO";
    default: return "another type";
    }
}

/* The ELF identification and header fields dlopen relies on; 0 when this build can load
 * such an object. */
static int check_header(const ElfW(Ehdr) *eh, char *why, size_t len)
{
    if (memcmp(eh->e_ident, ELFMAG, SELFMAG) != 0)
        return bad(why, len, "not an ELF file (it does not begin with 0x7f 'ELF')");
    if (eh->e_ident[EI_CLASS] != HOST_CLASS)
        return bad(why, len, "an ELF%s object, this build loads ELF%d ones",
                   eh->e_ident[EI_CLASS] == ELFCLASS32   ? "32"
                   : eh->e_ident[EI_CLASS] == ELFCLASS64 ? "64"
                                                         : " (unknown class)",
                   __ELF_NATIVE_CLASS);
    if (eh->e_ident[EI_DATA] != HOST_DATA)
        return bad(why, len, "its byte order is not this build's (%s-endian)",
                   HOST_DATA == ELFDATA2LSB ? "little" : "big");
    if (eh->e_ident[EI_VERSION] != EV_CURRENT || eh->e_version != EV_CURRENT)
        return bad(why, len, "ELF version %u (only %u exists)", (unsigned)eh->e_ident[EI_VERSION],
                   (unsigned)EV_CURRENT);
    if (eh->e_type != ET_DYN)
        return bad(why, len, "ELF type %u (%s), not a shared object", (unsigned)eh->e_type,
                   eh->e_type == ET_REL    ? "a relocatable object: link it with -shared"
                   : eh->e_type == ET_EXEC ? "an executable"
                   : eh->e_type == ET_CORE ? "a core dump"
                                           : "unknown");
#ifdef HOST_MACHINE
    if (eh->e_machine != HOST_MACHINE)
        return bad(why, len, "built for ELF machine %u (%s), this build runs on %u (%s)",
                   (unsigned)eh->e_machine, machine_name(eh->e_machine), (unsigned)HOST_MACHINE,
                   machine_name(HOST_MACHINE));
#endif
    if (eh->e_phentsize != sizeof(ElfW(Phdr)))
        return bad(why, len, "program header entries of %u bytes (ELF%d's have %zu)",
                   (unsigned)eh->e_phentsize, __ELF_NATIVE_CLASS, sizeof(ElfW(Phdr)));
    if (eh->e_phnum == 0)
        return bad(why, len, "no program headers");
    if (eh->e_phnum == PN_XNUM)
        return bad(why, len, "%u or more program headers (the dynamic loader takes fewer)",
                   (unsigned)PN_XNUM);
    return 0;
}

/* The program header table and each segment's bytes inside the file. */
static int check_segments(int fd, const ElfW(Ehdr) *eh, uint64_t size, char *why, size_t len)
{
    uint64_t end;
    if (past_end(eh->e_phoff, (uint64_t)eh->e_phnum * eh->e_phentsize, size, &end))
        return bad(why, len, "truncated: its program header table ends at byte %" PRIu64
                   ", the file has %" PRIu64 " bytes", end, size);
    for (unsigned k = 0; k < eh->e_phnum; k++) {
        ElfW(Phdr) ph;
        if (read_at(fd, &ph, sizeof ph, eh->e_phoff + (uint64_t)k * sizeof ph) != 0)
            return bad(why, len, "its program header %u cannot be read (%s)", k, strerror(errno));
        /* every segment, not only PT_LOAD: the loader also reads PT_DYNAMIC, PT_NOTE... */
        if (ph.p_filesz > 0 && past_end(ph.p_offset, ph.p_filesz, size, &end))
            return bad(why, len, "truncated: segment %u (%s) ends at byte %" PRIu64
                       ", the file has %" PRIu64 " bytes", k, segment_name(ph.p_type), end, size);
    }
    return 0;
}

/* The section header table inside the file, when there is one (the loader does not read
 * it, but a file cut short anywhere before its end loses it: the linker writes it last). */
static int check_sections(int fd, const ElfW(Ehdr) *eh, uint64_t size, char *why, size_t len)
{
    if (eh->e_shoff == 0)
        return 0;
    if (eh->e_shentsize != sizeof(ElfW(Shdr)))
        return bad(why, len, "section header entries of %u bytes (ELF%d's have %zu)",
                   (unsigned)eh->e_shentsize, __ELF_NATIVE_CLASS, sizeof(ElfW(Shdr)));
    uint64_t end, count = eh->e_shnum;
    if (count == 0) { /* 65280 sections or more: the count is section 0's sh_size */
        ElfW(Shdr) s0;
        if (past_end(eh->e_shoff, sizeof s0, size, &end))
            return bad(why, len, "truncated: its section header table begins at byte %" PRIu64
                       ", the file has %" PRIu64 " bytes", (uint64_t)eh->e_shoff, size);
        if (read_at(fd, &s0, sizeof s0, eh->e_shoff) != 0)
            return bad(why, len, "its section header 0 cannot be read (%s)", strerror(errno));
        count = s0.sh_size;
    }
    uint64_t bytes = count > UINT64_MAX / sizeof(ElfW(Shdr)) ? UINT64_MAX : count * sizeof(ElfW(Shdr));
    if (past_end(eh->e_shoff, bytes, size, &end))
        return bad(why, len, "truncated: its section header table ends at byte %" PRIu64
                   ", the file has %" PRIu64 " bytes", end, size);
    return 0;
}

static int check_elf(int fd, uint64_t size, char *why, size_t len)
{
    ElfW(Ehdr) eh;
    if (size < sizeof eh)
        return bad(why, len, "%" PRIu64 " bytes, too short for an ELF header (%zu bytes)", size,
                   sizeof eh);
    if (read_at(fd, &eh, sizeof eh, 0) != 0)
        return bad(why, len, "its ELF header cannot be read (%s)", strerror(errno));
    return check_header(&eh, why, len) || check_segments(fd, &eh, size, why, len) ||
           check_sections(fd, &eh, size, why, len);
}

int sph2d_plugin_file_open(const char *path, char *why, size_t len)
{
    /* The type first, from the name: a device is never opened (opening one may act on it) */
    struct stat st;
    if (stat(path, &st) != 0) {
        snprintf(why, len, "cannot be examined (%s)", strerror(errno));
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        snprintf(why, len, "not a regular file (%s)", sph2d_file_kind(st.st_mode));
        return -1;
    }
    /* O_NONBLOCK: should the name have become a FIFO since, the open does not wait for a
     * writer, and fstat below refuses it */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        snprintf(why, len, "cannot be opened (%s)", strerror(errno));
        return -1;
    }
    if (fstat(fd, &st) != 0) {
        snprintf(why, len, "cannot be examined (%s)", strerror(errno));
        close(fd);
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        snprintf(why, len, "not a regular file (%s)", sph2d_file_kind(st.st_mode));
        close(fd);
        return -1;
    }
    if (check_elf(fd, (uint64_t)st.st_size, why, len) != 0) {
        close(fd);
        return -1;
    }
    return fd;
}

typedef struct name_probe {
    const char *name;
    int taken;
} name_probe;

static int probe_name(struct dl_phdr_info *info, size_t size, void *data)
{
    (void)size;
    name_probe *p = data;
    if (info->dlpi_name != NULL && strcmp(info->dlpi_name, p->name) == 0)
        p->taken = 1;
    return p->taken;
}

/* Whether an object already loaded in this process goes by `name` (dlopen of that name
 * would return it without opening anything). */
static int name_taken(const char *name)
{
    name_probe p = {name, 0};
    dl_iterate_phdr(probe_name, &p);
    return p.taken;
}

/* How many other descriptor numbers are tried when the first one's name is taken. */
#define SPARE_FDS 16

/* The object is loaded as /proc/self/fd/N of the descriptor that was checked, not by its
 * path: the path may name another file by the time dlopen opens it (a plugin rebuilt
 * beside a running suite: the linker writes a new file under the old name), and the one
 * dlopen would map is then one nobody checked, possibly still being written.  Through the
 * descriptor the check and the load see the same file.  (A file rewritten in place while
 * it loads is beyond any check; a private copy of every plugin would cost its size.)
 *
 * The dynamic loader knows the object by that name: $ORIGIN in its run path is
 * /proc/self/fd, and dlopen of a name an object already has returns that object without
 * opening anything.  A number whose name an object loaded earlier still holds is therefore
 * replaced by another (F_DUPFD), and the registry keeps each loaded object's descriptor
 * open until it unloads it, so that nothing else in the process gets that number meanwhile.
 * Without /proc (or without a free name after SPARE_FDS tries) the object is loaded by its
 * path. */
void *sph2d_plugin_file_dlopen(const char *path, int *fd, char *why, size_t len)
{
    int spare[SPARE_FDS], n_spare = 0, use = *fd;
    char name[64];
    snprintf(name, sizeof name, "/proc/self/fd/%d", use);
    while (name_taken(name) && n_spare < SPARE_FDS) {
        int d = fcntl(*fd, F_DUPFD_CLOEXEC, 0); /* the lowest free number: not `use` */
        if (d < 0)
            break;
        spare[n_spare++] = use;
        use = d;
        snprintf(name, sizeof name, "/proc/self/fd/%d", use);
    }
    int by_fd = !name_taken(name) && access(name, R_OK) == 0;
    dlerror();
    void *hd = dlopen(by_fd ? name : path, RTLD_NOW | RTLD_LOCAL);
    for (int k = 0; k < n_spare; k++)
        if (spare[k] != *fd)
            close(spare[k]);
    if (use != *fd) {
        close(*fd);
        *fd = use;
    }
    if (hd == NULL) {
        const char *d = dlerror();
        size_t n = strlen(name);
        /* dlopen names what it opened: the object's path says more than the descriptor's */
        if (d != NULL && by_fd && strncmp(d, name, n) == 0 && d[n] == ':' && d[n + 1] == ' ')
            d += n + 2;
        snprintf(why, len, "not a loadable shared object (%s)", d ? d : "dlopen failed");
    }
    return hd;
}
