/* Error records and the mapping of status codes to names and exit codes. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "sph2d/sph2d.h"
#include "log.h"

/* Whether byte c continues a UTF-8 sequence (a cut must not fall before it). */
static int utf8_continuation(unsigned char c) { return (c & 0xC0) == 0x80; }

/* A message longer than the record: its head and its tail with the middle left out, so that
 * the file and field (first) and the reason (last) are both kept whatever sits between them,
 * usually a long value or path. */
static void elide_middle(char *dst, size_t size, const char *src, size_t len)
{
    char mark[64];
    int m = snprintf(mark, sizeof mark, " [... %zu bytes left out ...] ", len);
    size_t room = size - 1 - (size_t)m;
    size_t head = room / 2, tail = room - head;
    while (head > 0 && utf8_continuation((unsigned char)src[head]))
        head--;
    size_t from = len - tail;
    while (from < len && utf8_continuation((unsigned char)src[from]))
        from++;
    snprintf(mark, sizeof mark, " [... %zu bytes left out ...] ", from - head);
    memcpy(dst, src, head);
    size_t at = head;
    size_t ml = strlen(mark);
    memcpy(dst + at, mark, ml);
    at += ml;
    memcpy(dst + at, src + from, len - from);
    dst[at + len - from] = '\0';
}

int sph2d_error_set(sph2d_error *err, int code, const char *fmt, ...)
{
    if (err == NULL || err->code != 0)
        return code; /* keep the first failure: it is the cause */
    err->code = code;
    va_list ap, aq;
    va_start(ap, fmt);
    va_copy(aq, ap);
    int len = vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
    if (len >= (int)sizeof err->message) {
        char *full = malloc((size_t)len + 1);
        /* without memory the message stays cut at the record's size */
        if (full != NULL && vsnprintf(full, (size_t)len + 1, fmt, aq) == len)
            elide_middle(err->message, sizeof err->message, full, (size_t)len);
        free(full);
    }
    va_end(aq);
    return code;
}

/* How byte c is shown inside a quoted value: itself, or an escape of 2 or 4 characters;
 * out receives it (5 bytes) and the width is returned. */
static size_t quote_byte(unsigned char c, char *out)
{
    static const char hex[] = "0123456789abcdef";
    const char *esc = c == '\0' ? "\\0" : c == '\n' ? "\\n" : c == '\t' ? "\\t" : c == '\r' ? "\\r"
                      : c == '"' ? "\\\"" : c == '\\' ? "\\\\" : NULL;
    if (esc != NULL) {
        memcpy(out, esc, 3);
        return 2;
    }
    if (c < 0x20 || c == 0x7f) {
        out[0] = '\\';
        out[1] = 'x';
        out[2] = hex[c >> 4];
        out[3] = hex[c & 15];
        out[4] = '\0';
        return 4;
    }
    out[0] = (char)c;
    out[1] = '\0';
    return 1;
}

static size_t quote_width(char c)
{
    char one[5];
    return quote_byte((unsigned char)c, one);
}

/* Shows bytes [from, to) of s at buf + *at. */
static void quote_put(char *buf, size_t *at, const char *s, size_t from, size_t to)
{
    for (size_t k = from; k < to; k++)
        *at += quote_byte((unsigned char)s[k], buf + *at);
}

const char *sph2d_quote(char *buf, size_t size, const char *s, size_t len)
{
    size_t shown = 0, at = 0;
    for (size_t k = 0; k < len; k++)
        shown += quote_width(s[k]);
    buf[at++] = '"';
    if (shown + 3 <= size) { /* in full: the quotes, the text and the NUL fit */
        quote_put(buf, &at, s, 0, len);
        memcpy(buf + at, "\"", 2);
        return buf;
    }
    /* its beginning and its end, each cut between characters, then its length */
    static const char dots[] = " ... ";
    char tail[48];
    snprintf(tail, sizeof tail, "\" (%zu bytes)", len);
    size_t room = size - 2 - (sizeof dots - 1) - strlen(tail);
    size_t head_room = room * 2 / 3, end_room = room - head_room;
    size_t h = 0, hw = 0;
    while (h < len && hw + quote_width(s[h]) <= head_room)
        hw += quote_width(s[h++]);
    while (h > 0 && h < len && utf8_continuation((unsigned char)s[h]))
        h--;
    size_t e = len, ew = 0;
    while (e > h && ew + quote_width(s[e - 1]) <= end_room)
        ew += quote_width(s[--e]);
    while (e < len && utf8_continuation((unsigned char)s[e]))
        e++;
    quote_put(buf, &at, s, 0, h);
    memcpy(buf + at, dots, sizeof dots - 1);
    at += sizeof dots - 1;
    quote_put(buf, &at, s, e, len);
    memcpy(buf + at, tail, strlen(tail) + 1);
    return buf;
}

void sph2d_error_clear(sph2d_error *err)
{
    if (err != NULL) {
        err->code = 0;
        err->message[0] = '\0';
    }
}

int sph2d_exit_code(int status)
{
    switch (status) {
    case SPH2D_OK: return 0;
    case SPH2D_ERR_INPUT:
    case SPH2D_ERR_PARAM:
    case SPH2D_ERR_PLUGIN:
    case SPH2D_ERR_ABI: return 2;
    case SPH2D_ERR_UNSTABLE:
    case SPH2D_ERR_DOMAIN: return 3;
    default: return 1;
    }
}

const char *sph2d_status_name(int status)
{
    switch (status) {
    case SPH2D_OK: return "ok";
    case SPH2D_ERR_PARAM: return "parameter error";
    case SPH2D_ERR_NOMEM: return "out of memory";
    case SPH2D_ERR_DOMAIN: return "value outside the law's domain";
    case SPH2D_ERR_UNSUPPORTED: return "unsupported";
    case SPH2D_ERR_INTERNAL: return "internal error";
    case SPH2D_ERR_ABI: return "ABI mismatch";
    case SPH2D_ERR_INPUT: return "input error";
    case SPH2D_ERR_IO: return "I/O error";
    case SPH2D_ERR_UNSTABLE: return "instability";
    case SPH2D_ERR_INTERRUPTED: return "interrupted";
    case SPH2D_ERR_PLUGIN: return "plugin error";
    default: return "unknown status";
    }
}

/* ------------------------------------------------------------------ log handler */

static sph2d_log_fn g_log_fn = NULL;
static void *g_log_user = NULL;

void sph2d_set_log_handler(sph2d_log_fn fn, void *user)
{
    g_log_fn = fn;
    g_log_user = user;
}

void sph2d_log_message(int level, const char *source, const char *message)
{
    sph2d_log_fn fn = g_log_fn;
    if (fn != NULL)
        fn(g_log_user, level, source ? source : "", message ? message : "");
}

const char *sph2d_file_kind(unsigned int st_mode)
{
    mode_t m = (mode_t)st_mode;
    return S_ISDIR(m)    ? "a directory"
           : S_ISFIFO(m) ? "a FIFO"
           : S_ISCHR(m)  ? "a character device"
           : S_ISBLK(m)  ? "a block device"
           : S_ISSOCK(m) ? "a socket"
           : S_ISLNK(m)  ? "a symbolic link"
           : S_ISREG(m)  ? "a regular file"
                         : "a file of an unknown type";
}
