-- A run of schema version 1, written out as SQL text and frozen: every later memsnav must open it
-- (docs/run-store.md, "Versions and migration"). Do not edit; a new schema version gets its own fixture.
PRAGMA application_id = 1297305174;  -- 0x4D534E56 "MSNV"
PRAGMA user_version = 1;
BEGIN;
CREATE TABLE meta (key TEXT PRIMARY KEY NOT NULL, value TEXT NOT NULL) WITHOUT ROWID;
CREATE TABLE channels (idx INTEGER PRIMARY KEY, name TEXT NOT NULL, unit TEXT NOT NULL);
CREATE TABLE events (id INTEGER PRIMARY KEY, t_ns INTEGER NOT NULL, kind TEXT NOT NULL,
                     detail TEXT NOT NULL DEFAULT '{}');
CREATE TABLE timing (id INTEGER PRIMARY KEY CHECK (id = 1), json TEXT NOT NULL);
CREATE TABLE state (id INTEGER PRIMARY KEY CHECK (id = 1), complete INTEGER NOT NULL,
                    samples INTEGER NOT NULL, first_t_ns INTEGER, last_t_ns INTEGER);
CREATE TABLE samples (t_ns INTEGER PRIMARY KEY, seq INTEGER NOT NULL, saturated INTEGER NOT NULL,
                      c0 REAL NOT NULL, c1 REAL NOT NULL, c2 REAL NOT NULL);
INSERT INTO meta VALUES ('schema_version', '1'), ('software_version', 'memsnav 0.1.0'),
                        ('profile', 'testbed-2007'), ('rate_hz', '100'), ('device', 'sim:fixture'),
                        ('adc_bits', '10');
INSERT INTO channels VALUES (0, 'acc_x_counts', 'counts'), (1, 'acc_y_counts', 'counts'),
                            (2, 'gyro_z_counts', 'counts');
INSERT INTO samples VALUES (0, 0, 0, 512, 500, 512), (10000000, 1, 0, 511, 501, 513),
                           (20000000, 2, 2, 513, 1023, 514), (30000000, 3, 0, 514, 502, 515);
INSERT INTO events (t_ns, kind, detail) VALUES (0, 'start', '{}'), (30000000, 'stop', '{"reason":"fixture"}');
INSERT INTO timing VALUES (1, '{"rate_hz":100,"dropped":0}');
INSERT INTO state VALUES (1, 1, 4, 0, 30000000);
COMMIT;
