// GRBL 1.1h conformance, kept as a table: each row is a setup, the bytes sent,
// and GRBL 1.1h's answer as read from its source (gnea/grbl: gcode.c
// gc_execute_line, protocol.c, system.c, report.c, motion_control.c, jog.c),
// which must be ours byte for byte. Rows marked "docs/firmware.md" are where GRBL's
// answer is undefined behaviour on the AVR (a value wrapping in 8 or 16 bits)
// and ours is an error instead; docs/firmware.md says why.
//
// Bytes: \001 in a setup or input runs the machine to idle there, \003 runs
// it for a quarter of a second; a setup ending in \002 leaves its motion
// running, otherwise it runs to idle and its output is dropped.
#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "firmware_host/firmware.h"
#include "tests/support/firmware_board.h"

namespace penrelief::fw {
namespace {

struct Row {
  const char* setup;
  const char* input;
  const char* grbl;    // GRBL 1.1h's answer
  const char* source;  // where in GRBL's source the answer comes from
};

const Row kRows[] = {
    {"", "G1 X10 Q5 F100\n", "error:20\r\n", "gcode.c: letter Q unsupported"},
    {"", "G1 X F100\n", "error:2\r\n", "read_float: no digit"},
    {"", "1 X10\n", "error:1\r\n", "letter not A-Z"},
    {"", "G1 X1.2.3 F100\n", "error:1\r\n", "number ends at second '.', '.' is no letter"},
    {"", "X1 X2\n", "error:25\r\n", "word repeated"},
    {"", "F-100\n", "error:4\r\n", "negative F"},
    {"", "S-1\n", "error:4\r\n", "negative S"},
    {"", "N-1 G0\n", "error:4\r\n", "negative N"},
    {"", "G4 P-1\n", "error:4\r\n", "negative P"},
    {"", "T-1\n", "error:4\r\n", "negative T"},
    {"", "G1.5 X1\n", "error:23\r\n", "G mantissa"},
    {"", "M3.5\n", "error:23\r\n", "M mantissa checked before the switch"},
    {"", "G\n", "error:2\r\n", "no value"},
    {"", "G-1\n", "error:20\r\n", "uint8 of -1 names no G"},
    {"", "G99999999999\n", "error:20\r\n", "past uint8: no such G"},
    {"", "M99999999999\n", "error:20\r\n", "past uint8: no such M"},
    {"", "N99999999999 G0\n", "error:27\r\n", "N > MAX_LINE_NUMBER"},
    {"", "N10000001\n", "error:27\r\n", "N > MAX_LINE_NUMBER"},
    {"", "N10000000\n", "ok\r\n", "N = MAX_LINE_NUMBER"},
    {"", "T256\n", "error:38\r\n", "T > MAX_TOOL_NUMBER, before the repeat check"},
    {"", "T5\n", "ok\r\n", "T tracked, no tool change"},
    {"", "A1\n", "error:20\r\n", "A axis not built"},
    {"", "G0 X1 P2\n", "error:36\r\n", "P unused"},
    {"", "G1 X1 F100 R5\n", "error:36\r\n", "R unused without an arc"},
    {"", "G1 X1 F100 I5\n", "error:36\r\n", "I unused without an arc"},
    {"", "L2\n", "error:36\r\n", "L unused without G10"},
    {"", "G4\n", "error:28\r\n", "G4 without P"},
    {"", "G4 P0.2 X1\n", "ok\r\n", "G4 with axis words: implicit G0 after the dwell"},
    {"", "G4 P3276.76\n", "error:38\r\n",
     "dwell past delay_sec's 16-bit count: docs/firmware.md deviation (GRBL wraps)"},
    {"", "G5 X1\n", "error:20\r\n", "no G5"},
    {"", "G38 X1 F100\n", "error:20\r\n", "G38 without .2-.5"},
    {"", "G38.1 X1 F100\n", "error:20\r\n", "G38.1 unsupported"},
    {"", "G90.1\n", "error:20\r\n", "G90.1 unsupported"},
    {"", "G91.1\n", "ok\r\n", "G91.1 accepted"},
    {"", "G61.1\n", "error:20\r\n", "G61.1 unsupported"},
    {"", "G64\n", "error:20\r\n", "G64 unsupported"},
    {"", "G43\n", "error:20\r\n", "G43 without .1"},
    {"", "G43.1 Z1\n", "ok\r\n", "dynamic TLO"},
    {"", "G43.1 X1\n", "error:37\r\n", "G43.1 takes Z only"},
    {"", "G49\n", "ok\r\n", "TLO cancel"},
    {"", "M6\n", "error:20\r\n", "no tool change"},
    {"", "M7\n", "error:20\r\n", "M7 not built (ENABLE_M7 off)"},
    {"", "M56\n", "error:20\r\n", "parking override not built"},
    {"", "M1\n", "ok\r\n", "optional stop ignored"},
    {"", "G17 G18\n", "error:21\r\n", "plane group twice"},
    {"", "G54 G55\n", "error:21\r\n", "coordinate group twice"},
    {"", "M8 M9\n", "error:21\r\n", "coolant group twice"},
    {"", "G1 G80\n", "error:21\r\n", "motion group twice"},
    {"", "G0 G1 X1\n", "error:24\r\n", "second motion command: axis conflict first"},
    {"", "G92 G0 X1\n", "error:24\r\n", "G92 then G0: axis conflict"},
    {"", "G0 G92 X1\n", "error:24\r\n", "G0 then G92: axis conflict"},
    {"", "G4 P1 G92 X0\n", "error:21\r\n", "two non-modal words"},
    {"", "G28 G30\n", "error:24\r\n", "two axis non-modals"},
    {"", "G28.1 G30.1\n", "error:21\r\n", "G28.1 G30.1: no axis command, one group"},
    {"", "G20 G21\n", "error:21\r\n", "units twice"},
    {"", "G90 G91\n", "error:21\r\n", "distance twice"},
    {"", "G93 G94\n", "error:21\r\n", "feed mode twice"},
    {"", "M3 M5\n", "error:21\r\n", "spindle twice"},
    {"", "M0 M2\n", "error:21\r\n", "program flow twice"},
    {"", "G43.1 Z1 G49\n", "error:24\r\n", "two tool-length commands"},
    {"", "G40\n", "ok\r\n", "cutter comp off accepted"},
    {"", "G61\n", "ok\r\n", "exact path accepted"},
    {"", "G17\n", "ok\r\n", "plane XY"},
    {"", "G18\n", "ok\r\n", "plane ZX"},
    {"", "G19\n", "ok\r\n", "plane YZ"},
    {"", "G20 G0 X1\n", "ok\r\n", "inches"},
    {"", "G80\n", "ok\r\n", "motion off"},
    {"", "G80 X1\n", "error:31\r\n", "axis words with G80"},
    {"", "G1 X10\n", "error:22\r\n", "no feed rate yet"},
    {"", "G93 G1 X1\n", "error:22\r\n", "inverse time needs F on the line"},
    {"", "G93 G1 X1 F2\n", "ok\r\n", "inverse time with F"},
    {"G93\n", "G94 G1 X1\n", "error:22\r\n", "G93 to G94 drops the feed"},
    {"", "M2\n", "[MSG:Pgm End]\r\nok\r\n", "program end message before ok"},
    {"", "M30\n", "[MSG:Pgm End]\r\nok\r\n", "program end"},
    {"", "M3 S500\n", "ok\r\n", "spindle on: pen"},
    {"", "M4 S500\n", "ok\r\n", "spindle ccw accepted"},
    {"", "M8\n", "ok\r\n", "flood accepted (no coolant hardware)"},
    {"", "M9\n", "ok\r\n", "coolant off"},
    {"", "G2 X1\n", "error:22\r\n", "arc: feed check before the arc checks"},
    {"", "G2 X1 F100\n", "error:35\r\n", "no offsets in plane"},
    {"", "G2 F100\n", "error:26\r\n", "G2 without axis words"},
    {"", "G2 Z1 I1 F100\n", "error:32\r\n", "no axis words in the XY plane"},
    {"", "G2 X0 Y0 R5 F100\n", "error:33\r\n", "R form: target is the start"},
    {"", "G2 X20 R5 F100\n", "error:34\r\n", "R smaller than half the chord"},
    {"", "G2 X10 I4 F100\n", "error:33\r\n", "radii differ by 2 mm"},
    {"", "G2 X10 I5 F100\n", "ok\r\n", "semicircle, IJ form"},
    {"", "G3 X10 Y10 R10 F100\n", "ok\r\n", "R form, quarter"},
    {"", "G3 X10 Y10 R-10 F100\n", "ok\r\n", "R form, three quarters"},
    {"", "G2 X10 I5.002 F100\n", "ok\r\n", "radii within 0.005 mm"},
    {"", "G18 G2 Z10 K5 F100\n", "ok\r\n", "ZX plane"},
    {"", "G19 G2 Y10 J5 F100\n", "ok\r\n", "YZ plane"},
    {"", "G19 G2 X10 I5 F100\n", "error:32\r\n", "X not in the YZ plane"},
    {"", "G2 X10 I5 R5 F100\n", "error:36\r\n", "R form leaves I unused"},
    {"", "G20 G2 X1 I0.5 F10\n", "ok\r\n", "arc in inches"},
    {"", "G10 L2 P1\n", "error:26\r\n", "G10 without axis words"},
    {"", "G10 L3 P1 X1\n", "error:20\r\n", "G10 L3"},
    {"", "G10 P1 X1\n", "error:20\r\n", "G10 without L: L0 unsupported"},
    {"", "G10 L2 X1\n", "ok\r\n", "G10 L2 without P: the active system"},
    {"", "G10 L2 P7 X1\n", "error:29\r\n", "P past G59"},
    {"", "G10 L2 P1 R1 X1\n", "error:20\r\n", "G10 L2 R"},
    {"", "G10 L20 P1 X5\n", "ok\r\n", "G10 L20"},
    {"", "G92\n", "error:26\r\n", "G92 without axis words"},
    {"", "G92 X5\n", "ok\r\n", "G92"},
    {"", "G92.1\n", "ok\r\n", "G92.1"},
    {"", "G92.2\n", "error:20\r\n", "G92.2 unsupported"},
    {"", "G28.2\n", "error:20\r\n", "G28.2 unsupported"},
    {"", "G28\n", "ok\r\n", "G28 home (at it)"},
    {"", "G28.1\n", "ok\r\n", "G28.1 stores"},
    {"", "G30.1\n", "ok\r\n", "G30.1 stores"},
    {"", "G53 X1\n", "ok\r\n", "G53 with G0"},
    {"", "G53 G2 X1 I1 F100\n", "error:30\r\n", "G53 needs G0 or G1"},
    {"", "G59 X1\n", "ok\r\n", "G59"},
    {"G10 L2 P1 X10 Y5\n", "\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:10.000,5.000,0.000>\r\n",
     "WCO on the first report"},
    {"G92 X5 Y5\n", "\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:-5.000,-5.000,0.000>\r\n",
     "G92 in WCO"},
    {"$10=0\nG92 X5\n", "\?", "<Idle|WPos:5.000,0.000,0.000|FS:0,0|WCO:-5.000,0.000,0.000>\r\n",
     "WPos with $10=0"},
    {"G10 L2 P2 X7\nG55\n", "\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:7.000,0.000,0.000>\r\n",
     "G55 selects P2"},
    {"G0 X3 Y4\nG28.1\n", "$#\n",
     "[G54:0.000,0.000,0.000]\r\n[G55:0.000,0.000,0.000]\r\n[G56:0.000,0.000,0.000]\r\n[G57:0.000,"
     "0.000,0.000]\r\n[G58:0.000,0.000,0.000]\r\n[G59:0.000,0.000,0.000]\r\n[G28:3.000,4.000,0.000]"
     "\r\n[G30:0.000,0.000,0.000]\r\n[G92:0.000,0.000,0.000]\r\n[TLO:0.000]\r\n[PRB:0.000,0.000,0."
     "000:0]\r\nok\r\n",
     "$# after G28.1"},
    {"G0 X3\nG10 L20 P1 X0\n", "$#\n",
     "[G54:3.000,0.000,0.000]\r\n[G55:0.000,0.000,0.000]\r\n[G56:0.000,0.000,0.000]\r\n[G57:0.000,"
     "0.000,0.000]\r\n[G58:0.000,0.000,0.000]\r\n[G59:0.000,0.000,0.000]\r\n[G28:0.000,0.000,0.000]"
     "\r\n[G30:0.000,0.000,0.000]\r\n[G92:0.000,0.000,0.000]\r\n[TLO:0.000]\r\n[PRB:0.000,0.000,0."
     "000:0]\r\nok\r\n",
     "G10 L20 at X3"},
    {"G43.1 Z2\n", "$#\n",
     "[G54:0.000,0.000,0.000]\r\n[G55:0.000,0.000,0.000]\r\n[G56:0.000,0.000,0.000]\r\n[G57:0.000,"
     "0.000,0.000]\r\n[G58:0.000,0.000,0.000]\r\n[G59:0.000,0.000,0.000]\r\n[G28:0.000,0.000,0.000]"
     "\r\n[G30:0.000,0.000,0.000]\r\n[G92:0.000,0.000,0.000]\r\n[TLO:2.000]\r\n[PRB:0.000,0.000,0."
     "000:0]\r\nok\r\n",
     "TLO in $#"},
    {"G0 X3 Y4\nG28.1\nG0 X1 Y1\n", "G28 X2\n\001\?",
     "ok\r\n<Idle|MPos:3.000,1.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n",
     "G28 X2: via X2 to the stored X, Y stays"},
    {"", "$\n",
     "[HLP:$$ $# $G $I $N $x=val $Nx=line $J=line $SLP $C $X $H ~ ! \? ctrl-x]\r\nok\r\n",
     "help line"},
    {"", "$G\n", "[GC:G0 G54 G17 G21 G90 G94 M5 M9 T0 F0 S0]\r\nok\r\n", "parser state"},
    {"G1 F100\nG91\nG20\nM3 S300\nM8\nT2\nG55\nG18\n", "$G\n",
     "[GC:G1 G55 G18 G20 G91 G94 M3 M8 T2 F100 S300]\r\nok\r\n",
     "parser state, F in mm/min ($13=0)"},
    {"", "$I\n", "[VER:1.1h.20190830:]\r\n[OPT:V,15,128]\r\nok\r\n", "build info"},
    {"$I=penrelief\n", "$I\n", "[VER:1.1h.20190830:PENRELIEF]\r\n[OPT:V,15,128]\r\nok\r\n",
     "stored build info"},
    {"", "$N\n", "$N0=\r\n$N1=\r\nok\r\n", "no startup lines"},
    {"", "$X\n", "ok\r\n", "$X when not in alarm"},
    {"", "$H\n", "error:5\r\n", "homing disabled"},
    {"", "$C\n", "[MSG:Enabled]\r\nok\r\n", "check mode on"},
    {"$C\n", "$C\n", "[MSG:Disabled]\r\nok\r\n\r\nGrbl 1.1h ['$' for help]\r\n",
     "check mode off: reset after the ok"},
    {"", "$SLP\n", "ok\r\n[MSG:Sleeping]\r\n", "sleep message after the ok"},
    {"$SLP\n", "G0 X1\n\?", "<Sleep|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n",
     "asleep: lines wait, status answers"},
    {"", "$RST=$\n", "[MSG:Restoring defaults]\r\nok\r\n\r\nGrbl 1.1h ['$' for help]\r\n",
     "restore then reset"},
    {"", "$RST=#\n", "[MSG:Restoring defaults]\r\nok\r\n\r\nGrbl 1.1h ['$' for help]\r\n",
     "clear parameters then reset"},
    {"", "$RST=x\n", "error:3\r\n", "unknown restore"},
    {"", "$$$\n", "error:3\r\n", "trailing characters after $$"},
    {"", "$GX\n", "error:3\r\n", "trailing characters after $G"},
    {"", "$ABC\n", "error:2\r\n", "setting number expected"},
    {"", "$SLPX\n", "error:3\r\n", "trailing characters after $SLP"},
    {"", "$10=2\n", "ok\r\n", "status mask"},
    {"", "$10=99999999999\n", "error:3\r\n",
     "8-bit setting out of range (GRBL wraps): docs/firmware.md"},
    {"", "$99999999999=1\n", "error:3\r\n", "setting number past 255"},
    {"", "$256=1\n", "error:3\r\n", "setting number past 255"},
    {"", "$999=1\n", "error:3\r\n", "no such setting"},
    {"", "$100=abc\n", "error:2\r\n", "bad value"},
    {"", "$100=-1\n", "error:4\r\n", "negative value"},
    {"", "$10=1x\n", "error:3\r\n", "trailing characters after the value"},
    {"", "$0=2\n", "error:6\r\n", "step pulse under 3 us"},
    {"", "$20=1\n", "error:10\r\n", "soft limits need homing"},
    {"", "$1=25.5\n", "ok\r\n", "integer setting truncated"},
    {"", "$32=1\n", "ok\r\n", "laser mode accepted (stored, no laser)"},
    {"", "$12=0.01\n", "ok\r\n", "arc tolerance"},
    {"G1 X50 F100\n\002", "$$\n", "error:8\r\n", "$$ refused during motion"},
    {"G1 X50 F100\n\002", "$X\n", "ok\r\n", "$X any time"},
    {"G1 X50 F100\n\002", "$#\n", "error:8\r\n", "$# idle or alarm only"},
    {"", "$J=X10 F100\n", "ok\r\n", "jog"},
    {"", "$J=X10\n", "error:22\r\n", "jog without F"},
    {"", "$J=G0X10F100\n", "error:16\r\n", "G0 in a jog"},
    {"", "$J=G91X1F100\n", "ok\r\n", "incremental jog"},
    {"", "$J=G53X1F100\n", "ok\r\n", "machine jog"},
    {"", "$J=M3X1F100\n", "error:16\r\n", "M3 in a jog"},
    {"", "$J=X1F100S10\n", "error:36\r\n", "S in a jog"},
    {"", "$J=G4P1X1F100\n", "error:16\r\n", "dwell in a jog"},
    {"", "$J X1\n", "error:3\r\n", "no '=' after $J"},
    {"", "$J=\n", "error:22\r\n", "empty jog: no F"},
    {"G1 X50 F100\n\002", "$J=X1F100\n", "error:8\r\n", "jog during a cycle"},
    {"$J=X50F100\n\002", "$J=X60F100\n", "ok\r\n", "jog while jogging"},
    {"$J=X50F100\n\002", "\?", "<Jog|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n",
     "jog state"},
    {"$C\n", "$J=X1F100\n", "error:8\r\n", "jog in check mode"},
    {"$C\n", "G0 X1\n", "ok\r\n", "check mode: parsed, not moved"},
    {"$C\n", "G4 P10\n", "ok\r\n", "check mode: no dwell"},
    {"$C\n", "G1 X1\n", "error:22\r\n", "check mode: errors as usual"},
    {"$C\n", "M2\n", "[MSG:Pgm End]\r\nok\r\n", "check mode: program end"},
    {"$C\n", "G0 X1\n\?", "ok\r\n<Check|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n",
     "check state, no motion"},
    {"\?\?", "\221\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:110,100,100>\r\n", "feed +10"},
    {"\?\?", "\222\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:90,100,100>\r\n", "feed -10"},
    {"\?\?", "\223\223\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:102,100,100>\r\n", "feed +1"},
    {"\?\?", "\224\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:99,100,100>\r\n", "feed -1"},
    {"\?\?", "\221\221\221\221\221\221\221\221\221\221\221\221\221\221\221\?",
     "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:200,100,100>\r\n", "feed at most 200"},
    {"\?\?", "\222\222\222\222\222\222\222\222\222\222\222\222\222\222\222\?",
     "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:10,100,100>\r\n", "feed at least 10"},
    {"\?\?\221\221\?", "\220\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,100>\r\n",
     "feed reset"},
    {"\?\?", "\226\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,50,100>\r\n", "rapid 50"},
    {"\?\?", "\227\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,25,100>\r\n", "rapid 25"},
    {"\?\?\227\?", "\225\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,100>\r\n",
     "rapid 100"},
    {"\?\?", "\232\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,110>\r\n", "spindle +10"},
    {"\?\?", "\233\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,90>\r\n", "spindle -10"},
    {"\?\?", "\234\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,101>\r\n", "spindle +1"},
    {"\?\?", "\235\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,99>\r\n", "spindle -1"},
    {"\?\?\232\?", "\231\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,100>\r\n",
     "spindle reset"},
    {"M3 S500\n\?\?", "\232\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,550|Ov:100,100,110|A:S>\r\n",
     "spindle override on S, A:S"},
    {"M4 S2000\n\?\?", "\233\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,1000|Ov:100,100,90|A:C>\r\n",
     "S 1800 clamped to $30, A:C"},
    {"M8\n\?\?", "\226\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,50,100|A:F>\r\n",
     "flood in A:"},
    {"\?\?", "\241\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,100|A:F>\r\n",
     "0xA1 toggles flood"},
    {"", "\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n",
     "first report: WCO"},
    {"\?", "\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,100>\r\n", "second report: Ov"},
    {"\?\?", "\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0>\r\n", "third report: neither"},
    {"$10=3\n", "\?", "<Idle|MPos:0.000,0.000,0.000|Bf:15,128|FS:0,0|WCO:0.000,0.000,0.000>\r\n",
     "Bf with $10=3"},
    {"", "!\?", "<Hold:0|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n",
     "hold while idle"},
    {"!", "~\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n", "cycle start"},
    {"", "\030", "\r\nGrbl 1.1h ['$' for help]\r\n", "soft reset"},
    {"", "\205\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n",
     "jog cancel while idle: nothing"},
    {"", "M0\n\?~", "<Hold:0|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\nok\r\n",
     "M0 holds; ok after cycle start"},
    {"", "G38.2 Z-1 F100\n", "ALARM:5\r\n[PRB:0.000,0.000,0.000:0]\r\nok\r\n",
     "probe never touches: alarm 5"},
    {"", "G38.3 Z-1 F100\n", "[PRB:0.000,0.000,-1.000:0]\r\nok\r\n", "probe without error"},
    {"", "G38.2 Z-1\n", "error:22\r\n", "probe without feed"},
    {"", "G38.2 F100\n", "error:26\r\n", "probe without axis words"},
    {"", "G38.2 Z0 F100\n", "error:33\r\n", "probe to where it is"},
    {"G1 X50 F100\n\030", "G0 X1\n", "error:9\r\n", "reset during motion: alarm 3 locks g-code"},
    {"G1 X50 F100\n\030", "$G\n", "[GC:G0 G54 G17 G21 G90 G94 M5 M9 T0 F0 S0]\r\nok\r\n",
     "$G in alarm"},
    {"G1 X50 F100\n\030", "$X\n", "[MSG:Caution: Unlocked]\r\nok\r\n", "unlock"},
    {"G1 X50 F100\n\030", "$J=X1F100\n", "error:8\r\n", "jog in alarm"},
    {"", "g1 x1 f100\n", "ok\r\n", "lower case raised"},
    {"", "G0 (move) X1\n", "ok\r\n", "paren comment"},
    {"", "G0 X1 ; to X1\n", "ok\r\n", "semicolon comment"},
    {"", "(only a comment)\n", "ok\r\n", "comment line: ok"},
    {"", "\n", "ok\r\n", "empty line: ok"},
    {"", "G0X1\r", "ok\r\n", "CR ends a line"},
    {"", "G0X1\r\n", "ok\r\nok\r\n", "CRLF: the LF is an empty line"},
    {"", "/G0 X1\n", "ok\r\n", "block delete ignored"},
    {"", "G4P0.0000000000000000000000000000000000000000000000000000000000000000000000000\n",
     "ok\r\n", "78 characters"},
    {"", "G4P0.00000000000000000000000000000000000000000000000000000000000000000000000000\n",
     "ok\r\n", "79 characters"},
    {"", "G4P0.000000000000000000000000000000000000000000000000000000000000000000000000000\n",
     "error:11\r\n", "80 characters: overflow"},
    {"", "G4 P0                                                                                \n",
     "ok\r\n", "spaces do not count"},
    {"",
     "G0X1("
     "cccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccc)"
     "\n",
     "ok\r\n", "comments do not count"},
    // mc_reset(): the steppers are killed, and ALARM:3 raised, only in a cycle,
    // a homing cycle or a jog, or while a hold is still decelerating
    // (STEP_CONTROL_EXECUTE_HOLD); a completed hold clears that flag
    // (protocol_exec_rt_system, EXEC_CYCLE_STOP).
    {"G1 X50 F600\n\002", "\003!\001\030G0 X1\n", "\r\nGrbl 1.1h ['$' for help]\r\nok\r\n",
     "reset after a completed hold (Hold:0): no alarm"},
    {"G1 X50 F600\n\002", "\003!\030G0 X1\n",
     "ALARM:3\r\n\r\nGrbl 1.1h ['$' for help]\r\n[MSG:'$H'|'$X' to unlock]\r\nerror:9\r\n",
     "reset while the hold decelerates: ALARM:3"},
    {"G1 X1 F600\nG1 X2\nG1 X3\nG1 X4\nG1 X5\nG1 X6\nG1 X7\nG1 X8\nG1 X9\nG1 X10\nG1 X11\nG1 "
     "X12\nG1 X13\nG1 X14\nG1 X15\nG1 X16\n\002",
     "\030", "ALARM:3\r\nok\r\n\r\nGrbl 1.1h ['$' for help]\r\n[MSG:'$H'|'$X' to unlock]\r\n",
     "reset in a cycle: ALARM:3, then the line waiting in mc_line for room answers ok"},
    {"", "G4 P10\n\003\030\?",
     "ok\r\n\r\nGrbl 1.1h ['$' for help]\r\n<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,"
     "0.000>\r\n",
     "reset in a dwell: no alarm (Idle); delay_sec returns and the G4 line answers ok"},
    {"", "M0\n\030G0 X1\n", "ok\r\n\r\nGrbl 1.1h ['$' for help]\r\nok\r\n",
     "reset in an M0 pause: no alarm, the M0 line answers ok"},
    {"$22=1\nG0 X5\n", "$H\n\030",
     "ALARM:6\r\nok\r\n\r\nGrbl 1.1h ['$' for help]\r\n[MSG:'$H'|'$X' to "
     "unlock]\r\n",
     "reset in a homing cycle: EXEC_ALARM_HOMING_FAIL_RESET"},
    {"", "G4 P10\n\003\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\nok\r\n",
     "a dwell is timed Idle, after protocol_buffer_synchronize"},
    // report_ovr_counter is zeroed by spindle_set_state and coolant_set_state
    // (spindle_sync, coolant_sync, program end), so Ov: and A: come at once.
    {"\?\?", "M3 S500\n\?", "ok\r\n<Idle|MPos:0.000,0.000,0.000|FS:0,500|Ov:100,100,100|A:S>\r\n",
     "M3: spindle_set_state, Ov: and A:S on the next report"},
    {"M3 S500\n\?\?", "M5\n\?", "ok\r\n<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,100>\r\n",
     "M5: Ov: without A: on the next report (the pen is up)"},
    {"M3 S500\n\?\?", "S300\n\?",
     "ok\r\n<Idle|MPos:0.000,0.000,0.000|FS:0,300|Ov:100,100,100|A:S>\r\n",
     "a new S with the spindle on: spindle_sync"},
    {"\?\?", "M8\n\?", "ok\r\n<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,100|A:F>\r\n",
     "M8: coolant_set_state"},
    {"M3 S500\n\?\?", "M2\n\?\?",
     "[MSG:Pgm End]\r\nok\r\n<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n<Idle|"
     "MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,100>\r\n",
     "M2: system_flag_wco_change and spindle_set_state; a WCO report defers Ov: by one"},
    {"\?\?\221\?", "M2\n\?\?",
     "[MSG:Pgm End]\r\nok\r\n<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n<Idle|"
     "MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,100>\r\n",
     "M2 restores the overrides (RESTORE_OVERRIDES_AFTER_PROGRAM_END)"},
    {"$C\n\?\?", "M3 S500\n\?", "ok\r\n<Check|MPos:0.000,0.000,0.000|FS:0,0>\r\n",
     "check mode: spindle_sync returns at once, nothing refreshed, the spindle stays off"},
    // report_wco_counter is zeroed by system_flag_wco_change: G10 on the active
    // system, a new coordinate system, G92, G92.1, a new tool length offset,
    // program end, and $13.
    {"\?", "G10 L2 P2 X5\n\?", "ok\r\n<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,100>\r\n",
     "G10 on an inactive system: no WCO refresh"},
    {"\?", "G10 L2 P1 X5\n\?",
     "ok\r\n<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:5.000,0.000,0.000>\r\n",
     "G10 on the active system: WCO at once"},
    {"\?", "G43.1 Z2\n\?", "ok\r\n<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,2.000>\r\n",
     "a new tool length offset: WCO at once"},
    {"\?", "$13=1\n\?", "ok\r\n<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n",
     "$13: WCO at once (settings.c)"},
    {"\?\?\?\?\?\?\?\?\?\?", "\?", "<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n",
     "idle: WCO every 10 reports (REPORT_WCO_REFRESH_IDLE_COUNT)"},
    // Pn: only for an active pin (REPORT_FIELD_PIN_STATE); Bf: with $10 bit 2.
    {"$22=1\n", "$H\n\001\?",
     "ok\r\n<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>\r\n",
     "no Pn: after homing: the pull-off leaves every switch open, and no other pin exists here"},
    {"$10=2\n", "\?", "<Idle|WPos:0.000,0.000,0.000|Bf:15,128|FS:0,0|WCO:0.000,0.000,0.000>\r\n",
     "$10=2: WPos and Bf:"},
    {"$10=3\nG1 X1 F600\nG1 X2\nG1 X3\nG1 X4\nG1 X5\nG1 X6\nG1 X7\nG1 X8\nG1 X9\nG1 X10\nG1 "
     "X11\nG1 X12\nG1 X13\nG1 X14\nG1 X15\nG1 X16\nG1 X17\nG1 X18\n\002",
     "\?",
     "<Run|MPos:0.000,0.000,0.000|Bf:0,114|FS:0,0|WCO:0.000,0.000,0.000>\r\nok\r\nok\r\nok\r\n",
     "Bf: with the planner full: 0 blocks, and 14 bytes of two lines waiting"},
};

class TableBoard {
 public:
  TableBoard() {
    Settings s;
    s.axisSign[0] = s.axisSign[1] = s.axisSign[2] = -1;  // GRBL's own frame: [OPT:V,...]
    fw.Init(&hal, s);
  }
  void RunToIdle() { test::RunToIdle(fw, hal, 100000); }
  void RunFor(double seconds) {
    const double end = hal.now + seconds;
    while (hal.now < end) {
      hal.now = std::min(end, hal.now + std::min(fw.NextEventIn(), 0.01));
      fw.Tick();
      fw.Poll();
    }
  }
  // Bytes as a sender writes them, one at a time into the receive interrupt.
  void Feed(const std::string& bytes) {
    for (char c : bytes) {
      if (c == '\001') {
        RunToIdle();
        continue;
      }
      if (c == '\002') continue;
      if (c == '\003') {
        RunFor(0.25);
        continue;
      }
      fw.OnRxByte(static_cast<uint8_t>(c));
      fw.Poll();
    }
  }
  test::BareHal hal;
  Firmware fw;
};

TEST(Conformance, EveryRowAnswersAsGrbl11h) {
  int rows = 0;
  for (const Row& r : kRows) {
    TableBoard b;
    std::string setup = r.setup;
    b.Feed(setup);
    if (setup.empty() || setup.back() != '\002') b.RunToIdle();
    b.hal.out.clear();
    b.Feed(r.input);
    b.RunToIdle();
    EXPECT_EQ(b.hal.out, r.grbl) << "setup '" << r.setup << "' input '" << r.input << "' ("
                                 << r.source << ")";
    ++rows;
  }
  EXPECT_GE(rows, 120);
  RecordProperty("rows", rows);
}

}  // namespace
}  // namespace penrelief::fw
