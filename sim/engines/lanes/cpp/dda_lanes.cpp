// Lane harness of the DDA (report Section V.3): the procedure of the project's
// sim/engines/harness/dda.cpp (reset, load port with the machine held, 48 word times of 20
// clocks per 960-clock cycle, A/D writes due at each word boundary with the machine held one
// clock per word, reload flags, the check port's record after each word, the 8 D/A words at
// each cycle end) for LANES copies at once. A/D words share clocks and channels across lanes;
// their values may differ per lane. Upsets (the RTL's upset inputs) are the same in all lanes.
#include "lanes_harness.h"

static const int BIT_TIMES = 20, UNITS = 48, CHANNELS = 15, DA_CHANNELS = 8, INC_ADDRS = 64;

struct dda_record {           // as sim/engines/harness/dda.h
    uint32_t cycle;
    uint8_t unit, dz, ch_dz, flags;
    uint32_t y, r, w;
};

struct DH : Core {
    uint64_t clock = 0, cycle = 0;
    int64_t last_io = -1;
    std::vector<int64_t> ad_clock;
    std::vector<uint8_t> ad_channel;
    std::vector<uint32_t> ad_value;          // n x LANES
    size_t ad_next = 0;
    std::vector<uint8_t> reload;
    std::vector<uint64_t> upset_clock;
    std::vector<uint8_t> upset_kind;
    size_t upset_next = 0;
    void write_ad(int channel, const uint32_t *values) {
        set(P_ad_write_en, 1, 1); set(P_ad_write_addr, N_ad_write_addr, channel);
        set_lanes(P_ad_write_data, N_ad_write_data, values);
        tick();
        set(P_ad_write_en, 1, 0);
    }
    void record(dda_record *r, int l) {
        r->cycle = (uint32_t)cycle;
        r->unit = (uint8_t)get(P_check__unit, N_check__unit, l);
        r->dz = (uint8_t)get(P_check__dz, N_check__dz, l);
        r->ch_dz = (uint8_t)get(P_check__ch_dz, N_check__ch_dz, l);
        r->flags = (uint8_t)(get(P_check__y_overflow, 1, l) | get(P_check__lost, 1, l) << 1
                   | get(P_check__load, 1, l) << 2 | get(P_check__checked, 1, l) << 3
                   | get(P_check__cp, 1, l) << 4 | get(P_check__ch_cp, 1, l) << 5
                   | (get(P_check__valid, 1, l) ? 0 : 0x80));
        r->y = (uint32_t)get(P_check__y, N_check__y, l);
        r->r = (uint32_t)get(P_check__r, N_check__r, l);
        r->w = (uint32_t)get(P_check__w, N_check__w, l);
    }
};

extern "C" {
LANE_COMMON_API(dl)

void *dl_create(void) {
    DH *h = new DH();
    h->set(P_run, 1, 0); h->set(P_reload, 1, 0); h->set(P_load_en, 1, 0);
    h->set(P_ad_write_en, 1, 0);
    h->set(P_upset_y, 1, 0); h->set(P_upset_r, 1, 0); h->set(P_upset_inc, 1, 0);
    return h;
}
void dl_destroy(void *p) { delete (DH *)p; }
void dl_reset(void *p) { DH *h = (DH *)p; h->set(P_rst, 1, 1); h->tick(); h->set(P_rst, 1, 0); }
void dl_held_tick(void *p) { DH *h = (DH *)p; h->set(P_run, 1, 0); h->tick(); }

void dl_load(void *p, const uint8_t *sel, const uint8_t *addr, const uint64_t *data, int n) {
    DH *h = (DH *)p;
    h->set(P_run, 1, 0);
    for (int i = 0; i < n; i++) {
        h->set(P_load_en, 1, 1); h->set(P_load_sel, N_load_sel, sel[i]);
        h->set(P_load_addr, N_load_addr, addr[i]); h->set(P_load_data, N_load_data, data[i]);
        h->tick();
    }
    h->set(P_load_en, 1, 0);
}

void dl_set_ad(void *p, const int64_t *clock, const uint8_t *channel, const uint32_t *values, int n) {
    DH *h = (DH *)p;
    h->ad_clock.assign(clock, clock + n);
    h->ad_channel.assign(channel, channel + n);
    h->ad_value.assign(values, values + (size_t)n * LANES);
    h->ad_next = 0;
}
void dl_set_reload(void *p, const uint8_t *reload, int n) { ((DH *)p)->reload.assign(reload, reload + n); }
void dl_set_upsets(void *p, const uint64_t *clock, const uint8_t *kind, int n) {
    DH *h = (DH *)p;
    h->upset_clock.assign(clock, clock + n);
    h->upset_kind.assign(kind, kind + n);
    h->upset_next = 0;
}

// records: LANES x (cycles * 48) if keep; da: LANES x (cycles * 8)
void dl_run(void *p, int cycles, int keep, dda_record *rec, int32_t *da) {
    DH *h = (DH *)p;
    size_t rcap = (size_t)cycles * UNITS, dcap = (size_t)cycles * DA_CHANNELS;
    int nr = 0, nd = 0;
    h->set(P_run, 1, 1);
    for (int k = 0; k < cycles; k++) {
        uint64_t next = h->cycle + 1;
        h->set(P_reload, 1, next < h->reload.size() ? h->reload[next] != 0 : 0);
        for (int u = 0; u < UNITS; u++) {
            int64_t now = (int64_t)h->clock;
            while (h->ad_next < h->ad_clock.size() && h->ad_clock[h->ad_next] <= h->last_io) h->ad_next++;
            if (h->ad_next < h->ad_clock.size() && h->ad_clock[h->ad_next] <= now) {
                h->set(P_run, 1, 0);
                while (h->ad_next < h->ad_clock.size() && h->ad_clock[h->ad_next] <= now) {
                    h->write_ad(h->ad_channel[h->ad_next], &h->ad_value[h->ad_next * LANES]);
                    h->ad_next++;
                }
                h->set(P_run, 1, 1);
            }
            h->last_io = now;
            while (h->upset_next < h->upset_clock.size() && h->upset_clock[h->upset_next] < h->clock) h->upset_next++;
            bool ups = h->upset_next < h->upset_clock.size() && h->upset_clock[h->upset_next] < h->clock + BIT_TIMES;
            bool fl = h->flip_within(h->clock, h->clock + BIT_TIMES);
            if (ups || fl) {
                for (int i = 0; i < BIT_TIMES; i++) {
                    int uy = 0, ur = 0, ui = 0;
                    while (h->upset_next < h->upset_clock.size() && h->upset_clock[h->upset_next] == h->clock + i) {
                        uint8_t kk = h->upset_kind[h->upset_next++];
                        if (kk == 1) uy = 1; else if (kk == 2) ur = 1; else ui = 1;
                    }
                    h->set(P_upset_y, 1, uy); h->set(P_upset_r, 1, ur); h->set(P_upset_inc, 1, ui);
                    h->tick();
                    h->flips_at(h->clock + i);
                }
                h->set(P_upset_y, 1, 0); h->set(P_upset_r, 1, 0); h->set(P_upset_inc, 1, 0);
            } else {
                for (int i = 0; i < BIT_TIMES; i++) h->tick();
            }
            h->clock += BIT_TIMES;
            if (keep) {
                for (int l = 0; l < LANES; l++) h->record(&rec[l * rcap + nr], l);
                nr++;
            }
        }
        for (int j = 0; j < DA_CHANNELS; j++) {
            h->set(P_da_addr, N_da_addr, j);
            for (int l = 0; l < LANES; l++) da[l * dcap + nd] = (int32_t)h->get(P_da_data, N_da_data, l);
            nd++;
        }
        h->cycle++;
    }
}

// per lane: y[48], r[48], w[15], inc[64], da[8] (LANES x each), alarm[LANES]
void dl_state(void *p, uint64_t *clock, uint32_t *y, uint32_t *r, uint32_t *w, uint8_t *inc,
              uint32_t *da, int *alarm) {
    DH *h = (DH *)p;
    *clock = h->clock;
    h->set(P_run, 1, 0);
    for (int a = 0; a < INC_ADDRS; a++) {
        h->set(P_peek_addr, N_peek_addr, a);
        for (int l = 0; l < LANES; l++) {
            inc[l * INC_ADDRS + a] = (uint8_t)h->get(P_peek_inc, N_peek_inc, l);
            if (a < UNITS) { y[l * UNITS + a] = (uint32_t)h->get(P_peek_y, N_peek_y, l);
                             r[l * UNITS + a] = (uint32_t)h->get(P_peek_r, N_peek_r, l); }
            if (a < CHANNELS) w[l * CHANNELS + a] = (uint32_t)h->get(P_peek_w, N_peek_w, l);
        }
    }
    for (int j = 0; j < DA_CHANNELS; j++) {
        h->set(P_da_addr, N_da_addr, j);
        for (int l = 0; l < LANES; l++) da[l * DA_CHANNELS + j] = (uint32_t)h->get(P_da_data, N_da_data, l);
    }
    for (int l = 0; l < LANES; l++) alarm[l] = (int)h->get(P_alarm, 1, l);
}

double dl_bench(void *p, uint64_t clocks) {
    DH *h = (DH *)p;
    h->set(P_run, 1, 1);
    for (uint64_t i = 0; i < clocks; i++) h->tick();
    return 0.0;
}
}
