// shiftlaw_spi: an SPI peripheral (mode 0: CPOL = 0, CPHA = 0, MSB first; the flight computer
// is the master) that carries one control step per transaction. Part of shiftlaw; the generated
// <top>_spi wrapper instantiates it around a compiled core. Do not edit in a design directory.
//
// A transaction (CS low to CS high) is one frame of bytes, MSB first:
//   MOSI: IN_BYTES input bytes (the law's inputs, in order, each sign-extended to whole bytes),
//         then GAP_BYTES + 1 + OUT_BYTES bytes the peripheral ignores;
//   MISO: zero during the input and gap bytes, then the status byte, then OUT_BYTES bytes (the
//         outputs, in order, each sign-extended to whole bytes).
// The frame goes to the core on the sampling edge of its last input bit; the GAP_BYTES (at
// least one) give the core its latency before the status byte is loaded. A frame whose CS rises
// before its last input bit is dropped: nothing is computed and the sequence number stays.
//
// Status byte: bit 7 fresh (the outputs that follow are this frame's result), bits 6..4 the
// sequence number (results produced since reset, mod 8), bits 3..0 saturated (output k at its
// range limit; bit 3 covers outputs 3 and later).
//
// Clock domains: none cross. sclk, cs_n and mosi are oversampled in the core clock domain
// through two-flop synchronisers, and their edges found there, so every flop here runs on clk.
// The price is the SPI clock: a change on a pin is seen 2 to 3 clk cycles later, and MISO,
// updated on sclk's falling edge as seen here, must settle before the master samples it half an
// sclk period later. sclk high and low times of 4 clk cycles each cover that with a cycle to
// spare for the pads: f_sclk <= f_clk / 8 (6 MHz on the UP5K's 48 MHz oscillator). CS must stay
// high for at least 3 clk cycles between frames.
`default_nettype none

module shiftlaw_spi #(
    parameter IN_BYTES = 1,
    parameter GAP_BYTES = 1,
    parameter OUT_BYTES = 1
) (
    input wire clk,
    input wire rst,
    input wire sclk,
    input wire cs_n,
    input wire mosi,
    output wire miso,
    output wire miso_oe,  // drive MISO only while selected (a shared bus)
    output wire [8*IN_BYTES-1:0] frame,
    output reg frame_valid,  // one cycle: frame holds a whole input frame
    input wire result_valid,  // the core's out_valid
    input wire [8*OUT_BYTES-1:0] result,
    input wire [3:0] saturated,  // with result_valid
    output wire fresh  // a result newer than the last frame waits to be read
);
  localparam IN_BITS = 8 * IN_BYTES;
  localparam OUT_BITS = 8 * (OUT_BYTES + 1);
  localparam CW = $clog2(8 * (IN_BYTES + GAP_BYTES) + OUT_BITS + 2);
  localparam integer LAST_IN_I = IN_BITS - 1;  // the frame's last input bit
  localparam integer LOAD_AT_I = 8 * (IN_BYTES + GAP_BYTES);  // bits sampled at status load
  localparam [CW-1:0] LAST_IN = LAST_IN_I[CW-1:0];
  localparam [CW-1:0] LOAD_AT = LOAD_AT_I[CW-1:0];

  // Two-flop synchronisers; a third flop of sclk finds its edges, mosi aligned with it.
  reg [2:0] sclk_s;
  reg [1:0] cs_s;
  reg [1:0] mosi_s;
  always @(posedge clk) begin
    sclk_s <= {sclk_s[1:0], sclk};
    cs_s <= {cs_s[0], cs_n};
    mosi_s <= {mosi_s[0], mosi};
  end
  wire selected = ~cs_s[1];
  wire rising = selected & sclk_s[1] & ~sclk_s[2];
  wire falling = selected & ~sclk_s[1] & sclk_s[2];

  reg [CW-1:0] bits;  // rising edges sampled in this transaction, saturating
  reg [IN_BITS-1:0] in_sr;
  reg [OUT_BITS-1:0] out_sr;
  reg [OUT_BITS-2:0] result_r;  // the newest result: status bits 6..0, then the outputs
  reg fresh_r;
  reg [2:0] seq;

  always @(posedge clk) begin
    frame_valid <= 1'b0;
    if (rst || !selected) begin
      bits <= {CW{1'b0}};
      out_sr <= {OUT_BITS{1'b0}};
    end else begin
      if (rising) begin
        if (bits <= LAST_IN) in_sr <= {in_sr[IN_BITS-2:0], mosi_s[1]};
        if (bits == LAST_IN) frame_valid <= 1'b1;
        if (bits != {CW{1'b1}}) bits <= bits + 1'b1;
      end
      if (falling) begin
        if (bits == LOAD_AT) out_sr <= {fresh_r, result_r};
        else out_sr <= {out_sr[OUT_BITS-2:0], 1'b0};
      end
    end
  end

  always @(posedge clk) begin
    if (rst) begin
      seq <= 3'd0;
      fresh_r <= 1'b0;
      result_r <= {(OUT_BITS - 1) {1'b0}};
    end else if (result_valid) begin
      seq <= seq + 3'd1;
      fresh_r <= 1'b1;
      result_r <= {seq + 3'd1, saturated, result};
    end else if (frame_valid) begin
      fresh_r <= 1'b0;
    end
  end

  assign frame = in_sr;
  assign miso = out_sr[OUT_BITS-1];
  assign miso_oe = ~cs_n;
  assign fresh = fresh_r;
endmodule

`default_nettype wire
