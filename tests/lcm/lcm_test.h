/* Helpers of the LCM tests (they run inside their own network namespace: tools/lcm-netns). */
#ifndef RTD_LCM_TEST_H
#define RTD_LCM_TEST_H

#include <lcm/lcm.h>
#include <stdlib.h>
#include <string.h>

/* A URL private to this test program: its own port, so programs never see each other. */
static inline const char *lcm_test_url(int port)
{
    static char url[80];
    snprintf(url, sizeof url, "udpm://239.255.76.67:%d?ttl=0", port);
    return url;
}

/* The last raw message seen on a channel. */
typedef struct {
    int count;
    int len;
    unsigned char data[8192];
} raw_sink_t;

static inline void raw_sink_cb(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    raw_sink_t *s = user;
    s->count++;
    s->len = (int)rbuf->data_size;
    if (rbuf->data_size <= sizeof s->data)
        memcpy(s->data, rbuf->data, rbuf->data_size);
}

/* Handle messages until want have arrived at *count or about timeout_ms passed. */
static inline void lcm_test_wait(lcm_t *l, const int *count, int want, int timeout_ms)
{
    for (int waited = 0; *count < want && waited < timeout_ms; waited += 10)
        lcm_handle_timeout(l, 10);
}

#endif
