/* The FMI 2.0 logger is printf-like (variadic), which stable Rust cannot define: this shim
 * formats the message with vsnprintf and hands the text to the Rust sink in the environment. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*gsa_sink_fn)(void *sink, const char *instance, int status, const char *category,
                            const char *text);

/* The component environment gsa passes: the sink function comes first. */
struct gsa_sink {
    gsa_sink_fn log;
};

void gsa_host_logger(void *env, const char *instance, int status, const char *category,
                     const char *fmt, ...) {
    struct gsa_sink *sink = (struct gsa_sink *)env;
    char small[2048];
    va_list ap;
    if (sink == NULL || sink->log == NULL) return;
    if (fmt == NULL) fmt = "";
    va_start(ap, fmt);
    int n = vsnprintf(small, sizeof small, fmt, ap);
    va_end(ap);
    if (n < 0) {
        sink->log(sink, instance, status, category, fmt);
        return;
    }
    if ((size_t)n < sizeof small) {
        sink->log(sink, instance, status, category, small);
        return;
    }
    char *big = malloc((size_t)n + 1);
    if (big == NULL) {
        sink->log(sink, instance, status, category, small);
        return;
    }
    va_start(ap, fmt);
    vsnprintf(big, (size_t)n + 1, fmt, ap);
    va_end(ap);
    sink->log(sink, instance, status, category, big);
    free(big);
}
