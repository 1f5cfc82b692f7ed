// memsnav reference firmware for an Arduino Uno (ATmega328P, 16 MHz, 10-bit ADC): the report's
// Robostix role. Samples A0, A1, A2 at 100 Hz from Timer1 and streams the memsnav serial line protocol
// v1 (docs/serial-protocol.md) at 115200 baud 8N1 over the Uno's USB-serial link.
// Not built in CI. Flash with the Arduino IDE (board "Arduino Uno") or arduino-cli (see the doc).
//
// Design: the timer interrupt only starts the sample (records the time and raises a flag), so the
// sample instants are regular whatever the serial link does; loop() converts the three channels and
// sends the frame. A sample whose deadline passed before loop() got to it is sent with the overrun flag.
#include <avr/interrupt.h>
#include <util/crc16.h>

namespace {

const uint8_t kPins[] = {A0, A1, A2};
const char* const kNames[] = {"acc_x_counts", "acc_y_counts", "gyro_z_counts"};
const uint8_t kChannels = 3;
const uint32_t kPeriodUs = 10000;         // 100 Hz
const uint16_t kHeaderEvery = 100;        // a header frame every second
const char kDevice[] = "arduino-uno-adc";
const char kProfile[] = "testbed-2007";

volatile bool g_due = false;              // set by the timer, cleared by loop()
volatile bool g_overrun = false;          // the timer fired again before loop() took the last sample
volatile uint32_t g_t_us = 0;             // micros() at the timer tick

uint32_t g_seq = 0;
uint16_t g_crc = 0xFFFF;

// CRC-16/CCITT-FALSE = avr-libc's XMODEM update (poly 0x1021, no reflection) started at 0xFFFF.
void put(uint8_t b) {
  Serial.write(b);
  g_crc = _crc_xmodem_update(g_crc, b);
}
void put_u32(uint32_t v) {
  for (uint8_t i = 0; i < 4; ++i) put(static_cast<uint8_t>(v >> (8 * i)));
}
void put_string(const char* s) {
  const uint8_t n = static_cast<uint8_t>(strlen(s));
  put(n);
  for (uint8_t i = 0; i < n; ++i) put(static_cast<uint8_t>(s[i]));
}
void begin_frame(uint8_t type, uint8_t length) {
  Serial.write(0xA5);  // the sync bytes are not in the CRC
  Serial.write(0x5A);
  g_crc = 0xFFFF;
  put(1);  // protocol version
  put(type);
  put(length);
}
void end_frame() {
  const uint16_t crc = g_crc;
  Serial.write(static_cast<uint8_t>(crc & 0xFF));
  Serial.write(static_cast<uint8_t>(crc >> 8));
}

void send_header() {
  uint8_t len = 7 + 1 + strlen(kDevice) + 1 + strlen(kProfile);
  for (uint8_t i = 0; i < kChannels; ++i) len += 1 + strlen(kNames[i]);
  begin_frame(0x01, len);
  put(10);  // ADC bits
  put(0);   // unsigned counts
  put_u32(kPeriodUs);
  put(kChannels);
  put_string(kDevice);
  put_string(kProfile);
  for (uint8_t i = 0; i < kChannels; ++i) put_string(kNames[i]);
  end_frame();
}

void send_sample(uint32_t t_us, bool overrun, const uint16_t* counts) {
  uint8_t saturated = 0;
  for (uint8_t i = 0; i < kChannels; ++i)
    if (counts[i] == 0 || counts[i] == 1023) saturated |= static_cast<uint8_t>(1U << i);
  begin_frame(0x02, 10 + 1 + 2 * kChannels);
  put_u32(g_seq);
  put_u32(t_us);
  put(overrun ? 0x01 : 0x00);
  put(kChannels);
  put(saturated);
  for (uint8_t i = 0; i < kChannels; ++i) {
    put(static_cast<uint8_t>(counts[i] & 0xFF));
    put(static_cast<uint8_t>(counts[i] >> 8));
  }
  end_frame();
  ++g_seq;
}

}  // namespace

// Timer1 in CTC mode: 16 MHz / 8 = 2 MHz ticks, OCR1A = 19999 -> every 10 ms.
ISR(TIMER1_COMPA_vect) {
  if (g_due) g_overrun = true;
  g_t_us = micros();
  g_due = true;
}

void setup() {
  Serial.begin(115200);
  analogReference(DEFAULT);  // AVCC, 5 V: the test bed's 10 bits over 5 V
  for (uint8_t i = 0; i < kChannels; ++i) pinMode(kPins[i], INPUT);
  cli();
  TCCR1A = 0;
  TCCR1B = _BV(WGM12) | _BV(CS11);  // CTC, prescaler 8
  OCR1A = static_cast<uint16_t>(kPeriodUs * 2 - 1);
  TIMSK1 = _BV(OCIE1A);
  sei();
  send_header();
}

void loop() {
  if (!g_due) return;
  uint32_t t_us;
  bool overrun;
  cli();
  t_us = g_t_us;
  overrun = g_overrun;
  g_due = false;
  g_overrun = false;
  sei();
  uint16_t counts[kChannels];
  for (uint8_t i = 0; i < kChannels; ++i) counts[i] = static_cast<uint16_t>(analogRead(kPins[i]));  // ~112 us each
  if (g_seq % kHeaderEvery == 0 && g_seq > 0) send_header();
  send_sample(t_us, overrun, counts);  // 24 bytes: 2.1 ms at 115200 baud, well inside 10 ms
}
