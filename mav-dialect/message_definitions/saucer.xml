<?xml version="1.0"?>
<mavlink>
  <!-- The CS Saucer boat dialect: common.xml (shipped by the `mavlink` crate, located at build
       time, never copied into this repository) plus the few things no standard message carries.

       Id choice (checked against every XML the `mavlink` 0.21 crate ships, in particular common,
       development and ardupilotmega with its includes uAvionix, icarous, loweheiser, cubepilot,
       csAirLink):
       - messages 53000..53003: the highest ids in use there are 42000/42001 (icarous),
         50001..50005 (cubepilot), 52000/52001 (uAvionix), 52500..52505 and 52600/52601
         (loweheiser, csAirLink) and 60000+ (storm32, ASLUAV). 53000+ is free in all of them;
         every one of our messages is MAVLink 2 only (id > 255), which is all we send.
       - MAV_CMD 45100: the used command ids above 30000 are 30001/30002, 31000..31014 (user
         commands, reserved for users' own ideas), 32000/32100, 40001/40002, 42000..42703 and
         43000..43006 (ardupilotmega), 60002+ (storm32, AVSSUAS). 45100 is free, fits MAV_CMD's
         uint16, and is the value the `mission` crate decodes (mission::wire::cmd::NAV_DOCK). -->
  <include>common.xml</include>
  <version>1</version>
  <dialect>0</dialect>
  <enums>
    <enum name="SAUCER_MODE">
      <description>Values of HEARTBEAT.custom_mode (and CURRENT_MODE / AVAILABLE_MODES.custom_mode).
        Numbered from 1 because CURRENT_MODE.intended_custom_mode uses 0 for "unknown". The names
        reach QGroundControl through the standard modes protocol (AVAILABLE_MODES).</description>
      <entry value="1" name="SAUCER_MODE_MANUAL">
        <description>Thrusters follow manual / RC input only.</description>
      </entry>
      <entry value="2" name="SAUCER_MODE_HOLD">
        <description>Station keeping at the current pose.</description>
      </entry>
      <entry value="3" name="SAUCER_MODE_EXPLORE">
        <description>Autonomous frontier exploration, building the map.</description>
      </entry>
      <entry value="4" name="SAUCER_MODE_AUTO">
        <description>Follow the uploaded mission.</description>
      </entry>
      <entry value="5" name="SAUCER_MODE_GUIDED">
        <description>Go to the point last given with MAV_CMD_DO_REPOSITION (or a guided dock).</description>
      </entry>
      <entry value="6" name="SAUCER_MODE_DOCK">
        <description>Final approach and berthing (entered by a dock command or mission item).</description>
      </entry>
      <entry value="7" name="SAUCER_MODE_RETURN">
        <description>Plan back to home and hold there.</description>
      </entry>
    </enum>
    <enum name="SAUCER_DOCK_SIDE">
      <description>How the berth heading of MAV_CMD_SAUCER_NAV_DOCK is given.</description>
      <entry value="0" name="SAUCER_DOCK_SIDE_HEADING">
        <description>Use the heading in param4 (yaw, degrees, clockwise from north).</description>
      </entry>
      <entry value="1" name="SAUCER_DOCK_SIDE_BOW">
        <description>Bow against the quay; heading computed from the quay edge in the map.</description>
      </entry>
      <entry value="2" name="SAUCER_DOCK_SIDE_STERN">
        <description>Stern against the quay; heading computed from the quay edge in the map.</description>
      </entry>
      <entry value="3" name="SAUCER_DOCK_SIDE_PORT">
        <description>Port side against the quay; heading computed from the quay edge in the map.</description>
      </entry>
      <entry value="4" name="SAUCER_DOCK_SIDE_STARBOARD">
        <description>Starboard side against the quay; heading computed from the quay edge in the map.</description>
      </entry>
    </enum>
    <enum name="SAUCER_CELL_STATE">
      <description>State of one map cell in one layer (2 bits). A MAP_TILE cell value holds the
        lidar layer in bits 0-1 and the proximity (ultrasonic) layer in bits 2-3.</description>
      <entry value="0" name="SAUCER_CELL_STATE_UNKNOWN">
        <description>Not observed yet.</description>
      </entry>
      <entry value="1" name="SAUCER_CELL_STATE_FREE">
        <description>Observed free water.</description>
      </entry>
      <entry value="2" name="SAUCER_CELL_STATE_OCCUPIED">
        <description>Observed occupied.</description>
      </entry>
      <entry value="3" name="SAUCER_CELL_STATE_RESERVED">
        <description>Reserved; a receiver treats it as occupied.</description>
      </entry>
    </enum>
    <enum name="SAUCER_TILE_ENCODING">
      <description>How MAP_TILE.data holds the tile's cells (row-major from the tile's top-left
        cell, rows top to bottom; cells past the map edge are not sent).</description>
      <entry value="0" name="SAUCER_TILE_ENCODING_RLE">
        <description>Run-length: each run is one byte (value in the high nibble, n in the low
          nibble); n &lt; 15 means a run of n+1 cells, n = 15 means the next byte b follows and
          the run is 16+b cells (16..271).</description>
      </entry>
      <entry value="1" name="SAUCER_TILE_ENCODING_PACKED">
        <description>Packed: two cells per byte, first cell in the low nibble. Used when it is
          shorter than the run-length form (at most 128 bytes for a 16x16 tile).</description>
      </entry>
    </enum>
    <enum name="SAUCER_WATCHDOG_STATE">
      <description>State of the firmware's command watchdog (BOAT_STATUS.watchdog).</description>
      <entry value="0" name="SAUCER_WATCHDOG_STATE_WAITING">
        <description>No command received since boot; thrusters neutral.</description>
      </entry>
      <entry value="1" name="SAUCER_WATCHDOG_STATE_OK">
        <description>Commands arrive in time; the last one is applied.</description>
      </entry>
      <entry value="2" name="SAUCER_WATCHDOG_STATE_TRIPPED">
        <description>Commands stopped for longer than the watchdog timeout; thrusters neutral.</description>
      </entry>
    </enum>
    <enum name="MAV_CMD">
      <entry value="45100" name="MAV_CMD_SAUCER_NAV_DOCK" hasLocation="true" isDestination="true">
        <description>Dock at a berth: transit along the planned path, align at a staging point
          param2 metres before the berth, glide in at param3 and hold there. No standard command
          carries a berth heading or side, an approach distance and a final speed together.
          Usable as a mission item (MISSION_ITEM_INT) and as a guided command (COMMAND_INT, frame
          GLOBAL_INT / GLOBAL_RELATIVE_ALT_INT / LOCAL_NED); both pass the same validation.</description>
        <param index="1" label="Side" enum="SAUCER_DOCK_SIDE">How the berth heading is given.</param>
        <param index="2" label="Approach" units="m" minValue="0">Approach (staging) distance; 0 or NaN: the DOCK_APPROACH parameter.</param>
        <param index="3" label="Speed" units="m/s" minValue="0">Final approach speed; 0 or NaN: the DOCK_SPEED parameter.</param>
        <param index="4" label="Heading" units="deg">Berth heading (clockwise from north) when Side is HEADING; ignored otherwise.</param>
        <param index="5" label="Latitude">Berth latitude (degE7 in *_INT frames) or local x north [m] in LOCAL_NED.</param>
        <param index="6" label="Longitude">Berth longitude (degE7 in *_INT frames) or local y east [m] in LOCAL_NED.</param>
        <param index="7" label="Altitude" units="m">Ignored (surface vessel).</param>
      </entry>
    </enum>
  </enums>
  <messages>
    <message id="53000" name="MAP_INFO">
      <description>Metadata of the boat's occupancy map. No standard message carries an
        occupancy grid; a ground station needs the grid geometry and the revision to place and
        refresh MAP_TILE messages. Sent on request (MAV_CMD_REQUEST_MESSAGE) and before every tile
        sync. Cell (row, col), row 0 at the top (north), has its centre at
        x = origin_x + (rows - 1 - row + 0.5) * resolution, y = origin_y + (col + 0.5) * resolution
        in the local NED frame of GPS_GLOBAL_ORIGIN.</description>
      <field type="float" name="origin_x" units="m">North coordinate of the map's south-west corner (local NED).</field>
      <field type="float" name="origin_y" units="m">East coordinate of the map's south-west corner (local NED).</field>
      <field type="float" name="resolution" units="m">Edge length of one square cell.</field>
      <field type="uint32_t" name="revision">Map revision; increases on every change of any cell.</field>
      <field type="uint16_t" name="rows">Number of cell rows (north-south).</field>
      <field type="uint16_t" name="cols">Number of cell columns (west-east).</field>
      <field type="uint8_t" name="tile_size">Tile edge in cells (tiles are tile_size x tile_size, the last row/column of tiles may be cut by the map edge).</field>
    </message>
    <message id="53001" name="MAP_TILE">
      <description>One tile of the occupancy map with both layer states per cell (SAUCER_CELL_STATE,
        lidar in bits 0-1, proximity in bits 2-3), compressed (SAUCER_TILE_ENCODING) so a whole
        256x256 map of a harbour crosses a 57 600-baud radio in a few seconds; after a full sync
        only tiles whose revision changed are sent. Requested with MAV_CMD_REQUEST_MESSAGE
        (param1 = 53001, param2 = 0 for all tiles or a revision R for the tiles changed after R).
        Trailing zero bytes of data are cut by MAVLink 2 payload truncation.</description>
      <field type="uint32_t" name="revision">Map revision at which this tile last changed.</field>
      <field type="uint16_t" name="tile_row">Tile row, 0 at the top (north) of the map.</field>
      <field type="uint16_t" name="tile_col">Tile column, 0 at the left (west) of the map.</field>
      <field type="uint8_t" name="encoding" enum="SAUCER_TILE_ENCODING">Encoding of data.</field>
      <field type="uint8_t" name="len" units="bytes">Number of used bytes in data.</field>
      <field type="uint8_t[240]" name="data">Encoded cells.</field>
    </message>
    <message id="53002" name="BOAT_THRUSTER_COMMAND">
      <description>Daemon to boat firmware at 50 Hz (the thruster PWM rate): the allocation's
        thrust and azimuth per thruster. No standard message carries an azimuth thruster's
        angle with its thrust; ACTUATOR_OUTPUT_STATUS has no sequence number for the watchdog
        report. Thruster index 0 is thruster 1 at the bow, 1 at -120 deg, 2 at +120 deg.</description>
      <field type="float[3]" name="thrust">Normalised thrust per thruster, -1 (full reverse) .. 1 (full ahead); NaN: neutral.</field>
      <field type="float[3]" name="angle" units="rad">Servo angle per thruster: direction of the force for positive thrust in the body frame, 0 = forward, clockwise positive.</field>
      <field type="uint16_t" name="seq">Command sequence number (wraps), echoed in BOAT_STATUS.last_seq.</field>
      <field type="uint8_t" name="target_system">System ID of the firmware.</field>
      <field type="uint8_t" name="target_component">Component ID of the firmware.</field>
      <field type="uint8_t" name="armed">1: apply the command; 0: drive neutral thrust (disarmed).</field>
    </message>
    <message id="53003" name="BOAT_STATUS">
      <description>Boat firmware to daemon, at 10 Hz: what the firmware applies and measures. No
        standard message reports the last applied command sequence and the watchdog state, which
        the daemon needs to know that its commands reach the thrusters.</description>
      <field type="uint32_t" name="time_boot_ms" units="ms">Firmware time since boot.</field>
      <field type="float" name="battery_voltage" units="V">Battery voltage; NaN if not measured.</field>
      <field type="float[3]" name="rpm" units="rpm">Motor speed per thruster (signed: negative = reverse); NaN if not measured.</field>
      <field type="uint16_t" name="last_seq">Sequence number of the last applied BOAT_THRUSTER_COMMAND.</field>
      <field type="uint16_t" name="rx_errors">Frames received with a bad CRC or length since boot (wraps).</field>
      <field type="uint8_t" name="watchdog" enum="SAUCER_WATCHDOG_STATE">Command watchdog state.</field>
    </message>
    <message id="53004" name="MAP_PATH">
      <description>The boat's planned path, for map views (the occupancy map's MAP_TILE has no room
        for it). TRAJECTORY_REPRESENTATION_WAYPOINTS would fit but is deprecated in common.xml
        (2025-03) and carries 5 points only. Up to 16 points from the point of the path nearest
        the boat to the goal, evenly spaced along the path; count = 0: no path. Streamed at
        2 Hz (SET_MESSAGE_INTERVAL changes it).</description>
      <field type="uint32_t" name="time_boot_ms" units="ms">Timestamp (time since the daemon started).</field>
      <field type="float[16]" name="x" units="m">North coordinates in the local NED frame; NaN beyond count.</field>
      <field type="float[16]" name="y" units="m">East coordinates in the local NED frame; NaN beyond count.</field>
      <field type="uint8_t" name="count">Number of valid points, 0 to 16.</field>
    </message>
  </messages>
</mavlink>
