/* APNG = PNG chunks of each frame (from stb_image_write) re-wrapped: the first
 * frame's IDAT stays, later frames' IDAT data go into fdAT chunks. */
#include "apng.h"

#include <stb_image_write.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct buf {
    unsigned char *data;
    size_t len, cap;
} buf;

static void buf_put(buf *b, const void *p, size_t n) {
    if (b->len + n > b->cap) {
        size_t cap = b->cap ? b->cap * 2 : 65536;
        while (cap < b->len + n) cap *= 2;
        unsigned char *d = realloc(b->data, cap);
        if (!d) return;
        b->data = d;
        b->cap = cap;
    }
    memcpy(b->data + b->len, p, n);
    b->len += n;
}

static void on_write(void *ctx, void *data, int size) { buf_put(ctx, data, (size_t)size); }

static uint32_t crc_table[256];
static void crc_init(void) {
    for (uint32_t n = 0; n < 256; n++) {
        uint32_t c = n;
        for (int k = 0; k < 8; k++) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        crc_table[n] = c;
    }
}
static uint32_t crc(const unsigned char *p, size_t n, uint32_t c) {
    for (size_t i = 0; i < n; i++) c = crc_table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
    return c;
}

static void be32(unsigned char *p, uint32_t v) {
    p[0] = (unsigned char)(v >> 24); p[1] = (unsigned char)(v >> 16); p[2] = (unsigned char)(v >> 8); p[3] = (unsigned char)v;
}

static void chunk(FILE *f, const char *type, const unsigned char *data, size_t len) {
    unsigned char hdr[8];
    be32(hdr, (uint32_t)len);
    memcpy(hdr + 4, type, 4);
    fwrite(hdr, 1, 8, f);
    if (len) fwrite(data, 1, len, f);
    uint32_t c = crc((const unsigned char *)type, 4, 0xFFFFFFFFu);
    c = crc(data, len, c) ^ 0xFFFFFFFFu;
    unsigned char cb[4];
    be32(cb, c);
    fwrite(cb, 1, 4, f);
}

dg_result dgs_write_apng(const char *path, const dg_image *frames, int count, int delay_ms) {
    if (!path || !frames || count <= 0) return DG_ERR_INVALID_ARGUMENT;
    for (int i = 0; i < count; ++i)
        if (!frames[i].pixels || frames[i].channels != 4 || frames[i].width != frames[0].width ||
            frames[i].height != frames[0].height)
            return DG_ERR_INVALID_ARGUMENT;
    crc_init();
    FILE *f = fopen(path, "wb");
    if (!f) return DG_ERR_IO;
    static const unsigned char sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    fwrite(sig, 1, 8, f);
    uint32_t seq = 0;
    for (int i = 0; i < count; ++i) {
        buf png = {0};
        /* zlib level 2 instead of stb's 8: 60-frame animations were most of
         * the gallery's time, for files barely smaller */
        int level = stbi_write_png_compression_level;
        stbi_write_png_compression_level = 2;
        stbi_write_png_to_func(on_write, &png, frames[i].width, frames[i].height, 4, frames[i].pixels, frames[i].width * 4);
        stbi_write_png_compression_level = level;
        size_t pos = 8;
        int frame_started = 0;
        while (png.data && pos + 12 <= png.len) {
            uint32_t len = (uint32_t)png.data[pos] << 24 | (uint32_t)png.data[pos + 1] << 16 | (uint32_t)png.data[pos + 2] << 8 |
                           png.data[pos + 3];
            const char *type = (const char *)png.data + pos + 4;
            const unsigned char *data = png.data + pos + 8;
            if (!memcmp(type, "IHDR", 4) && i == 0) {
                chunk(f, "IHDR", data, len);
                unsigned char actl[8];
                be32(actl, (uint32_t)count);
                be32(actl + 4, 0);
                chunk(f, "acTL", actl, 8);
            } else if (!memcmp(type, "IDAT", 4)) {
                unsigned char fctl[26];
                if (frame_started) goto data_only;
                frame_started = 1;
                be32(fctl, seq++);
                be32(fctl + 4, (uint32_t)frames[i].width);
                be32(fctl + 8, (uint32_t)frames[i].height);
                be32(fctl + 12, 0);
                be32(fctl + 16, 0);
                fctl[20] = (unsigned char)(delay_ms >> 8); fctl[21] = (unsigned char)delay_ms;
                fctl[22] = 0x03; fctl[23] = 0xE8; /* delay denominator 1000 */
                fctl[24] = 0; fctl[25] = 0;       /* dispose none, blend source */
                chunk(f, "fcTL", fctl, 26);
            data_only:
                if (i == 0) {
                    chunk(f, "IDAT", data, len);
                } else {
                    unsigned char *fd = malloc(len + 4);
                    if (fd) {
                        be32(fd, seq++);
                        memcpy(fd + 4, data, len);
                        chunk(f, "fdAT", fd, len + 4);
                        free(fd);
                    }
                }
            }
            pos += 12 + len;
        }
        free(png.data);
    }
    chunk(f, "IEND", NULL, 0);
    int err = ferror(f);
    fclose(f);
    return err ? DG_ERR_IO : DG_OK;
}
