<?xml version='1.0' encoding='utf-8'?>
<routes>
   <route id="26537" road_id="213" town="Town15">
      <waypoints>
         <position x="154.2" y="687.7" z="127.0" />
         <position x="152.2" y="687.8" z="127.1" />
         <position x="150.2" y="687.9" z="127.2" />
         <position x="148.3" y="687.9" z="127.3" />
         <position x="146.3" y="687.9" z="127.4" />
         <position x="144.3" y="687.9" z="127.5" />
         <position x="142.3" y="687.9" z="127.5" />
         <position x="140.4" y="687.8" z="127.6" />
         <position x="138.4" y="687.8" z="127.7" />
         <position x="136.4" y="687.6" z="127.8" />
         <position x="134.4" y="687.5" z="127.9" />
         <position x="132.4" y="687.3" z="128.0" />
         <position x="130.5" y="687.2" z="128.1" />
         <position x="128.5" y="687.0" z="128.2" />
         <position x="126.6" y="686.7" z="128.3" />
         <position x="124.6" y="686.4" z="128.4" />
         <position x="122.6" y="686.1" z="128.5" />
         <position x="120.7" y="685.8" z="128.6" />
         <position x="118.8" y="685.5" z="128.7" />
         <position x="116.8" y="685.1" z="128.8" />
         <position x="114.9" y="684.7" z="128.9" />
         <position x="112.9" y="684.3" z="129.0" />
         <position x="111.0" y="683.9" z="129.0" />
         <position x="109.1" y="683.4" z="129.1" />
         <position x="107.2" y="682.9" z="129.2" />
         <position x="105.3" y="682.4" z="129.3" />
         <position x="103.4" y="681.8" z="129.4" />
         <position x="101.5" y="681.3" z="129.5" />
         <position x="99.6" y="680.7" z="129.6" />
         <position x="97.7" y="680.0" z="129.7" />
         <position x="95.9" y="679.4" z="129.7" />
         <position x="94.0" y="678.7" z="129.8" />
         <position x="92.1" y="678.0" z="129.9" />
         <position x="90.3" y="677.3" z="130.0" />
         <position x="88.5" y="676.6" z="130.0" />
         <position x="86.7" y="675.8" z="130.1" />
         <position x="84.8" y="675.0" z="130.2" />
         <position x="83.0" y="674.2" z="130.3" />
         <position x="81.3" y="673.4" z="130.3" />
         <position x="79.5" y="672.5" z="130.4" />
         <position x="77.7" y="671.6" z="130.5" />
         <position x="75.9" y="670.7" z="130.6" />
         <position x="74.2" y="669.7" z="130.6" />
         <position x="72.5" y="668.8" z="130.7" />
         <position x="70.7" y="667.8" z="130.8" />
         <position x="69.1" y="666.8" z="130.8" />
         <position x="67.3" y="665.8" z="130.9" />
         <position x="65.7" y="664.7" z="131.0" />
         <position x="64.0" y="663.7" z="131.0" />
         <position x="62.3" y="662.6" z="131.1" />
         <position x="60.7" y="661.5" z="131.2" />
         <position x="59.1" y="660.4" z="131.2" />
         <position x="57.5" y="659.2" z="131.3" />
         <position x="55.8" y="658.1" z="131.4" />
         <position x="54.2" y="656.9" z="131.4" />
         <position x="52.6" y="655.7" z="131.5" />
         <position x="51.0" y="654.6" z="131.6" />
         <position x="49.4" y="653.4" z="131.6" />
         <position x="47.8" y="652.1" z="131.7" />
         <position x="46.2" y="650.9" z="131.8" />
         <position x="44.7" y="649.7" z="131.8" />
         <position x="43.1" y="648.5" z="131.9" />
         <position x="41.5" y="647.3" z="132.0" />
         <position x="39.9" y="646.1" z="132.0" />
         <position x="38.3" y="644.8" z="132.1" />
         <position x="36.8" y="643.6" z="132.2" />
         <position x="35.2" y="642.4" z="132.2" />
         <position x="33.6" y="641.2" z="132.3" />
      </waypoints>
      <scenarios>
         <scenario name="ParkingExit_1" type="ParkingExit">
            <trigger_point x="154.2" y="687.7" yaw="176.7" z="127.0" />
            <direction value="left" />
            <front_vehicle_distance value="9" />
            <behind_vehicle_distance value="9" />
         </scenario>
      </scenarios>
      <weathers>
         <weather route_percentage="0" cloudiness="-1.0" precipitation="-1.0" precipitation_deposits="-1.0" wetness="-1.0" wind_intensity="-1.0" sun_azimuth_angle="-1.0" sun_altitude_angle="-1.0" fog_density="-1.0" />
         <weather route_percentage="100" cloudiness="-1.0" precipitation="-1.0" precipitation_deposits="-1.0" wetness="-1.0" wind_intensity="-1.0" sun_azimuth_angle="-1.0" sun_altitude_angle="-1.0" fog_density="-1.0" />
      </weathers>
   </route>
   <route id="22535" road_id="392" town="Town12">
      <waypoints>
         <position x="1640.0" y="3098.7" z="362.6" />
         <position x="1642.0" y="3098.7" z="362.6" />
         <position x="1644.0" y="3098.7" z="362.6" />
         <position x="1646.0" y="3098.7" z="362.5" />
         <position x="1648.0" y="3098.7" z="362.5" />
         <position x="1650.0" y="3098.7" z="362.5" />
         <position x="1652.0" y="3098.7" z="362.4" />
         <position x="1654.0" y="3098.7" z="362.4" />
         <position x="1656.0" y="3098.7" z="362.4" />
         <position x="1658.0" y="3098.7" z="362.3" />
         <position x="1660.0" y="3098.7" z="362.3" />
         <position x="1662.0" y="3098.7" z="362.3" />
         <position x="1664.0" y="3098.7" z="362.2" />
         <position x="1666.0" y="3098.7" z="362.2" />
         <position x="1668.0" y="3098.7" z="362.2" />
         <position x="1670.0" y="3098.7" z="362.1" />
         <position x="1672.0" y="3098.7" z="362.1" />
         <position x="1674.0" y="3098.6" z="362.0" />
         <position x="1676.0" y="3098.6" z="362.0" />
         <position x="1678.0" y="3098.6" z="362.0" />
         <position x="1680.0" y="3098.6" z="361.9" />
         <position x="1682.0" y="3098.6" z="361.9" />
         <position x="1684.0" y="3098.6" z="361.9" />
         <position x="1686.0" y="3098.6" z="361.8" />
         <position x="1688.0" y="3098.6" z="361.8" />
         <position x="1690.0" y="3098.6" z="361.8" />
         <position x="1692.0" y="3098.6" z="361.7" />
         <position x="1694.0" y="3098.6" z="361.7" />
         <position x="1696.0" y="3098.6" z="361.7" />
         <position x="1698.0" y="3098.6" z="361.6" />
         <position x="1700.0" y="3098.6" z="361.6" />
         <position x="1702.0" y="3098.6" z="361.6" />
         <position x="1704.0" y="3098.6" z="361.5" />
         <position x="1706.0" y="3098.6" z="361.5" />
         <position x="1708.0" y="3098.6" z="361.4" />
         <position x="1710.0" y="3098.6" z="361.4" />
         <position x="1712.0" y="3098.6" z="361.4" />
         <position x="1714.0" y="3098.6" z="361.3" />
         <position x="1716.0" y="3098.6" z="361.3" />
         <position x="1718.0" y="3098.6" z="361.3" />
         <position x="1720.0" y="3098.6" z="361.2" />
         <position x="1722.0" y="3098.6" z="361.2" />
         <position x="1724.0" y="3098.6" z="361.2" />
         <position x="1726.0" y="3098.6" z="361.1" />
         <position x="1728.0" y="3098.6" z="361.1" />
         <position x="1730.0" y="3098.6" z="361.1" />
         <position x="1732.0" y="3098.6" z="361.0" />
         <position x="1734.0" y="3098.6" z="361.0" />
         <position x="1736.0" y="3098.6" z="360.9" />
         <position x="1738.0" y="3098.6" z="360.9" />
         <position x="1740.0" y="3098.6" z="360.9" />
         <position x="1742.0" y="3098.6" z="360.8" />
         <position x="1744.0" y="3098.6" z="360.8" />
         <position x="1746.0" y="3098.6" z="360.7" />
         <position x="1748.0" y="3098.6" z="360.7" />
         <position x="1750.0" y="3098.6" z="360.7" />
         <position x="1752.0" y="3098.6" z="360.6" />
         <position x="1754.0" y="3098.6" z="360.6" />
         <position x="1756.0" y="3098.6" z="360.6" />
         <position x="1758.0" y="3098.6" z="360.5" />
         <position x="1760.0" y="3098.6" z="360.5" />
         <position x="1762.0" y="3098.5" z="360.4" />
         <position x="1764.0" y="3098.5" z="360.4" />
         <position x="1766.0" y="3098.5" z="360.3" />
         <position x="1768.0" y="3098.5" z="360.3" />
         <position x="1770.0" y="3098.5" z="360.3" />
         <position x="1772.0" y="3098.5" z="360.2" />
         <position x="1774.0" y="3098.5" z="360.2" />
      </waypoints>
      <scenarios>
         <scenario name="StaticCutIn_1" type="StaticCutIn">
            <distance value="40" />
            <direction value="right" />
            <trigger_point x="1652.0" y="3098.7" yaw="-0.1" z="362.4" />
         </scenario>
      </scenarios>
      <weathers>
         <weather route_percentage="0" cloudiness="60.0" precipitation="0.0" precipitation_deposits="50.0" wetness="0.0" wind_intensity="10.0" sun_azimuth_angle="-1.0" sun_altitude_angle="45.0" fog_density="3.0" />
         <weather route_percentage="100" cloudiness="60.0" precipitation="0.0" precipitation_deposits="50.0" wetness="0.0" wind_intensity="10.0" sun_azimuth_angle="-1.0" sun_altitude_angle="45.0" fog_density="3.0" />
      </weathers>
   </route>
   <route id="34183" road_id="859" town="Town13">
      <waypoints>
         <position x="-4277.0" y="-297.0" z="169.9" />
         <position x="-4277.0" y="-295.0" z="169.9" />
         <position x="-4277.0" y="-293.0" z="169.9" />
         <position x="-4277.0" y="-291.0" z="169.9" />
         <position x="-4277.0" y="-289.0" z="169.9" />
         <position x="-4277.0" y="-287.0" z="170.0" />
         <position x="-4277.0" y="-285.0" z="170.0" />
         <position x="-4277.0" y="-283.0" z="170.0" />
         <position x="-4277.0" y="-281.0" z="170.0" />
         <position x="-4277.0" y="-279.0" z="170.0" />
         <position x="-4277.0" y="-277.0" z="170.0" />
         <position x="-4277.0" y="-275.0" z="170.1" />
         <position x="-4277.0" y="-273.0" z="170.1" />
         <position x="-4254.6" y="-252.5" z="170.4" />
         <position x="-4252.6" y="-252.5" z="170.4" />
         <position x="-4250.6" y="-252.5" z="170.4" />
         <position x="-4248.6" y="-252.5" z="170.4" />
         <position x="-4246.6" y="-252.5" z="170.5" />
         <position x="-4244.6" y="-252.5" z="170.5" />
         <position x="-4242.6" y="-252.5" z="170.5" />
         <position x="-4240.6" y="-252.5" z="170.5" />
         <position x="-4238.6" y="-252.5" z="170.5" />
         <position x="-4236.6" y="-252.5" z="170.6" />
         <position x="-4234.6" y="-252.5" z="170.6" />
         <position x="-4232.6" y="-252.5" z="170.6" />
         <position x="-4230.6" y="-252.5" z="170.6" />
         <position x="-4228.6" y="-252.5" z="170.6" />
      </waypoints>
      <scenarios>
         <scenario name="NonSignalizedJunctionLeftTurnEnterFlow_1" type="NonSignalizedJunctionLeftTurnEnterFlow">
            <trigger_point x="-4277.0" y="-288.0" yaw="90.0" z="170.0" />
            <flow_speed value="9" />
            <source_dist_interval from="18" to="26" />
         </scenario>
      </scenarios>
      <weathers>
         <weather route_percentage="0" cloudiness="60.0" precipitation="60.0" precipitation_deposits="60.0" wetness="0.0" wind_intensity="60.0" sun_azimuth_angle="-1.0" sun_altitude_angle="45.0" fog_density="3.0" />
         <weather route_percentage="100" cloudiness="60.0" precipitation="60.0" precipitation_deposits="60.0" wetness="0.0" wind_intensity="60.0" sun_azimuth_angle="-1.0" sun_altitude_angle="45.0" fog_density="3.0" />
      </weathers>
   </route>
</routes>
