/* The lockstep clock channel (rtd/linux/lockstep.h): a local SOCK_SEQPACKET socket, one message a
 * packet, so a message is never split or merged. */
#define _GNU_SOURCE
#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "rtd/linux/lockstep.h"

#define RTD_LS_MAGIC 0x52544c53u /* "RTLS" */

double rtd_ls_wall_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* name -> address; '@' makes it abstract (sun_path[0] = 0). Returns the address length. */
static socklen_t make_addr(const char *name, struct sockaddr_un *a, char *err, size_t errlen)
{
    memset(a, 0, sizeof *a);
    a->sun_family = AF_UNIX;
    const size_t len = strlen(name);
    if (len == 0 || len >= sizeof a->sun_path) {
        snprintf(err, errlen, "lockstep clock '%s': the name must have 1 to %zu characters", name,
                 sizeof a->sun_path - 1);
        return 0;
    }
    memcpy(a->sun_path, name, len);
    if (name[0] == '@') a->sun_path[0] = '\0';
    return (socklen_t)(offsetof(struct sockaddr_un, sun_path) + len + (name[0] == '@' ? 0 : 1));
}

int rtd_ls_listen(const char *name, char *err, size_t errlen)
{
    struct sockaddr_un a;
    const socklen_t alen = make_addr(name, &a, err, errlen);
    if (!alen) return -1;
    const int fd = socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
    if (fd < 0) {
        snprintf(err, errlen, "lockstep clock '%s': socket: %s", name, strerror(errno));
        return -1;
    }
    if (name[0] != '@') unlink(name); /* a path left by an earlier run */
    if (bind(fd, (struct sockaddr *)&a, alen) < 0 || listen(fd, 1) < 0) {
        snprintf(err, errlen, "lockstep clock '%s': %s%s", name, strerror(errno),
                 errno == EADDRINUSE ? " (another simulator listens there: give each run its own --clock)" : "");
        close(fd);
        return -1;
    }
    return fd;
}

int rtd_ls_accept(const int listen_fd, const int timeout_ms)
{
    struct pollfd p = { listen_fd, POLLIN, 0 };
    int r;
    do {
        r = poll(&p, 1, timeout_ms);
    } while (r < 0 && errno == EINTR);
    if (r < 0) return -1;
    if (r == 0) return -2;
    return accept4(listen_fd, NULL, NULL, SOCK_CLOEXEC | SOCK_NONBLOCK);
}

int rtd_ls_connect(const char *name, const double timeout_s, char *err, size_t errlen)
{
    struct sockaddr_un a;
    const socklen_t alen = make_addr(name, &a, err, errlen);
    if (!alen) return -1;
    const double until = rtd_ls_wall_s() + timeout_s;
    for (;;) {
        const int fd = socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
        if (fd < 0) {
            snprintf(err, errlen, "lockstep clock '%s': socket: %s", name, strerror(errno));
            return -1;
        }
        if (connect(fd, (struct sockaddr *)&a, alen) == 0) return fd;
        const int e = errno;
        close(fd);
        if ((e != ENOENT && e != ECONNREFUSED) || rtd_ls_wall_s() >= until) {
            snprintf(err, errlen, "lockstep clock '%s': no simulator listening after %.1f s (%s)", name, timeout_s,
                     strerror(e));
            return -1;
        }
        const struct timespec nap = { 0, 20000000 };
        nanosleep(&nap, NULL);
    }
}

int rtd_ls_send(const int fd, rtd_ls_msg_t *m)
{
    m->magic = RTD_LS_MAGIC;
    ssize_t r;
    do {
        r = send(fd, m, sizeof *m, MSG_NOSIGNAL);
    } while (r < 0 && errno == EINTR);
    if (r == (ssize_t)sizeof *m) return 0;
    if (r >= 0) errno = EPROTO;
    return -1;
}

int rtd_ls_recv(const int fd, rtd_ls_msg_t *m)
{
    ssize_t r;
    do {
        r = recv(fd, m, sizeof *m, MSG_DONTWAIT | MSG_TRUNC);
    } while (r < 0 && errno == EINTR);
    if (r < 0) return (errno == EAGAIN || errno == EWOULDBLOCK) ? 0 : (errno == ECONNRESET ? -1 : -2);
    if (r == 0) return -1;
    if (r != (ssize_t)sizeof *m || m->magic != RTD_LS_MAGIC || (m->kind != RTD_LS_TICK && m->kind != RTD_LS_TOCK)) {
        errno = EPROTO;
        return -2;
    }
    return 1;
}
