<routes><route id="1711" town="Town12">
         <waypoints>
            <position x="-497.6" y="3672.9" z="364.9" />
            <position x="-497.6" y="3670.9" z="364.8" />
            <position x="-497.6" y="3668.9" z="364.8" />
            <position x="-497.6" y="3666.9" z="364.8" />
            <position x="-497.6" y="3664.9" z="364.8" />
            <position x="-497.6" y="3662.9" z="364.7" />
            <position x="-497.6" y="3660.9" z="364.7" />
            <position x="-497.7" y="3658.9" z="364.7" />
            <position x="-497.7" y="3656.9" z="364.6" />
            <position x="-497.7" y="3654.9" z="364.6" />
            <position x="-497.7" y="3652.9" z="364.6" />
            <position x="-497.7" y="3650.9" z="364.5" />
            <position x="-497.7" y="3648.9" z="364.5" />
            <position x="-497.7" y="3646.9" z="364.5" />
            <position x="-497.7" y="3644.9" z="364.4" />
            <position x="-497.7" y="3642.9" z="364.4" />
            <position x="-497.7" y="3640.9" z="364.4" />
            <position x="-497.7" y="3638.9" z="364.3" />
            <position x="-497.7" y="3636.9" z="364.3" />
            <position x="-497.8" y="3634.9" z="364.3" />
            <position x="-497.8" y="3632.9" z="364.2" />
            <position x="-497.8" y="3630.9" z="364.2" />
            <position x="-497.8" y="3628.9" z="364.2" />
            <position x="-497.8" y="3626.9" z="364.1" />
            <position x="-497.8" y="3624.9" z="364.1" />
            <position x="-497.8" y="3622.9" z="364.1" />
            <position x="-497.8" y="3620.9" z="364.1" />
            <position x="-497.8" y="3618.9" z="364.0" />
            <position x="-497.8" y="3616.9" z="364.0" />
            <position x="-497.8" y="3614.9" z="364.0" />
            <position x="-497.8" y="3612.9" z="363.9" />
            <position x="-497.8" y="3610.9" z="363.9" />
            <position x="-497.9" y="3608.9" z="363.9" />
            <position x="-497.9" y="3606.9" z="363.8" />
            <position x="-497.9" y="3604.9" z="363.8" />
            <position x="-497.9" y="3602.9" z="363.8" />
            <position x="-497.9" y="3600.9" z="363.7" />
            <position x="-497.9" y="3598.9" z="363.7" />
            <position x="-497.9" y="3596.9" z="363.7" />
            <position x="-497.9" y="3594.9" z="363.7" />
            <position x="-497.9" y="3592.9" z="363.6" />
            <position x="-497.9" y="3590.9" z="363.6" />
            <position x="-497.9" y="3588.9" z="363.6" />
            <position x="-497.9" y="3586.9" z="363.5" />
            <position x="-498.0" y="3584.9" z="363.5" />
            <position x="-498.0" y="3582.9" z="363.5" />
            <position x="-498.0" y="3580.9" z="363.5" />
            <position x="-498.0" y="3578.9" z="363.4" />
            <position x="-498.0" y="3576.9" z="363.4" />
            <position x="-498.0" y="3574.9" z="363.4" />
            <position x="-498.0" y="3572.9" z="363.4" />
            <position x="-498.0" y="3570.9" z="363.3" />
            <position x="-498.0" y="3568.9" z="363.3" />
            <position x="-498.0" y="3566.9" z="363.3" />
            <position x="-498.0" y="3564.9" z="363.3" />
            <position x="-498.0" y="3562.9" z="363.3" />
            <position x="-498.0" y="3560.9" z="363.2" />
            <position x="-498.1" y="3558.9" z="363.2" />
            <position x="-498.1" y="3556.9" z="363.2" />
            <position x="-498.1" y="3554.9" z="363.2" />
            <position x="-498.1" y="3552.9" z="363.1" />
            <position x="-498.1" y="3550.9" z="363.1" />
            <position x="-498.1" y="3548.9" z="363.1" />
            <position x="-498.1" y="3546.9" z="363.1" />
            <position x="-498.1" y="3544.9" z="363.1" />
            <position x="-498.1" y="3542.9" z="363.1" />
            <position x="-498.1" y="3540.9" z="363.0" />
            <position x="-498.1" y="3538.9" z="363.0" />
         </waypoints>
         <scenarios>
            <scenario name="ParkingCutIn_1" type="ParkingCutIn">
               <direction value="left" />
               <trigger_point x="-497.7" y="3659.9" yaw="-90.2" z="364.7" />
            </scenario>
         </scenarios>
         <weathers>
            <weather cloudiness="100.0" fog_density="10.0" precipitation="50.0" precipitation_deposits="100.0" route_percentage="0" sun_altitude_angle="45.0" sun_azimuth_angle="-1.0" wetness="80.0" wind_intensity="80.0" />
            <weather cloudiness="100.0" fog_density="10.0" precipitation="50.0" precipitation_deposits="100.0" route_percentage="100" sun_altitude_angle="45.0" sun_azimuth_angle="-1.0" wetness="80.0" wind_intensity="80.0" />
         </weathers>
      </route>
      <route id="1773" town="Town12">
         <waypoints>
            <position x="-818.5" y="5288.0" z="376.3" />
            <position x="-818.5" y="5286.0" z="376.3" />
            <position x="-818.5" y="5284.0" z="376.3" />
            <position x="-818.5" y="5282.0" z="376.3" />
            <position x="-818.5" y="5280.0" z="376.3" />
            <position x="-818.5" y="5278.0" z="376.3" />
            <position x="-818.5" y="5276.0" z="376.3" />
            <position x="-818.5" y="5274.0" z="376.3" />
            <position x="-818.5" y="5272.0" z="376.3" />
            <position x="-818.5" y="5270.0" z="376.3" />
            <position x="-818.5" y="5268.0" z="376.3" />
            <position x="-818.5" y="5266.0" z="376.3" />
            <position x="-818.5" y="5264.0" z="376.3" />
            <position x="-818.5" y="5262.0" z="376.3" />
            <position x="-818.5" y="5260.0" z="376.3" />
            <position x="-818.5" y="5258.0" z="376.4" />
            <position x="-818.5" y="5256.0" z="376.4" />
            <position x="-818.6" y="5254.0" z="376.4" />
            <position x="-818.6" y="5252.0" z="376.4" />
            <position x="-818.6" y="5250.0" z="376.4" />
            <position x="-818.6" y="5248.0" z="376.4" />
            <position x="-818.6" y="5246.0" z="376.4" />
            <position x="-818.6" y="5244.0" z="376.4" />
            <position x="-818.6" y="5242.0" z="376.4" />
            <position x="-818.6" y="5240.0" z="376.4" />
            <position x="-818.6" y="5238.0" z="376.4" />
            <position x="-818.6" y="5236.0" z="376.4" />
            <position x="-818.6" y="5234.0" z="376.4" />
            <position x="-818.6" y="5232.0" z="376.4" />
            <position x="-818.6" y="5230.0" z="376.3" />
            <position x="-818.6" y="5228.0" z="376.3" />
            <position x="-818.6" y="5226.0" z="376.3" />
            <position x="-818.6" y="5224.0" z="376.3" />
            <position x="-818.6" y="5222.0" z="376.3" />
            <position x="-818.6" y="5220.0" z="376.3" />
            <position x="-818.6" y="5218.0" z="376.3" />
            <position x="-818.6" y="5216.0" z="376.3" />
            <position x="-818.6" y="5214.0" z="376.3" />
            <position x="-818.6" y="5212.0" z="376.3" />
            <position x="-818.6" y="5210.0" z="376.3" />
            <position x="-818.6" y="5208.0" z="376.3" />
            <position x="-818.6" y="5206.0" z="376.3" />
            <position x="-818.6" y="5204.0" z="376.3" />
            <position x="-818.6" y="5202.0" z="376.3" />
            <position x="-818.6" y="5200.0" z="376.3" />
            <position x="-818.7" y="5198.0" z="376.3" />
            <position x="-818.7" y="5196.0" z="376.3" />
            <position x="-818.7" y="5194.0" z="376.3" />
            <position x="-818.7" y="5192.0" z="376.3" />
            <position x="-818.7" y="5190.0" z="376.3" />
            <position x="-818.7" y="5188.0" z="376.3" />
            <position x="-818.7" y="5186.0" z="376.3" />
            <position x="-818.7" y="5184.0" z="376.3" />
            <position x="-818.7" y="5182.0" z="376.3" />
            <position x="-818.7" y="5180.0" z="376.3" />
            <position x="-818.7" y="5178.0" z="376.3" />
            <position x="-818.7" y="5176.0" z="376.3" />
            <position x="-818.7" y="5174.0" z="376.3" />
            <position x="-818.7" y="5172.0" z="376.3" />
            <position x="-818.7" y="5170.0" z="376.3" />
            <position x="-818.7" y="5168.0" z="376.3" />
            <position x="-818.7" y="5166.0" z="376.3" />
            <position x="-818.7" y="5164.0" z="376.3" />
            <position x="-818.7" y="5162.0" z="376.3" />
            <position x="-818.7" y="5160.0" z="376.3" />
            <position x="-818.7" y="5158.0" z="376.3" />
            <position x="-818.7" y="5156.0" z="376.3" />
            <position x="-818.7" y="5154.0" z="376.3" />
         </waypoints>
         <scenarios>
            <scenario name="ParkedObstacle_1" type="ParkedObstacle">
               <distance value="40" />
               <direction value="right" />
               <speed value="43" />
               <trigger_point x="-818.5" y="5278.0" yaw="269.9" z="376.3" />
            </scenario>
         </scenarios>
         <weathers>
            <weather cloudiness="100.0" fog_density="100.0" precipitation="100.0" precipitation_deposits="90.0" route_percentage="0" sun_altitude_angle="-90.0" sun_azimuth_angle="-1.0" wetness="100.0" wind_intensity="100.0" />
            <weather cloudiness="100.0" fog_density="100.0" precipitation="100.0" precipitation_deposits="90.0" route_percentage="100" sun_altitude_angle="-90.0" sun_azimuth_angle="-1.0" wetness="100.0" wind_intensity="100.0" />
         </weathers>
      </route>
      <route id="1790" town="Town12">
         <waypoints>
            <position x="592.3" y="3910.7" z="371.3" />
            <position x="590.3" y="3910.7" z="371.3" />
            <position x="588.3" y="3910.7" z="371.3" />
            <position x="586.3" y="3910.7" z="371.3" />
            <position x="584.3" y="3910.7" z="371.3" />
            <position x="582.3" y="3910.7" z="371.3" />
            <position x="580.3" y="3910.7" z="371.3" />
            <position x="578.3" y="3910.7" z="371.3" />
            <position x="576.3" y="3910.7" z="371.3" />
            <position x="574.3" y="3910.7" z="371.3" />
            <position x="572.3" y="3910.8" z="371.3" />
            <position x="570.3" y="3910.8" z="371.3" />
            <position x="568.3" y="3910.8" z="371.3" />
            <position x="566.3" y="3910.8" z="371.3" />
            <position x="564.3" y="3910.8" z="371.3" />
            <position x="562.3" y="3910.8" z="371.3" />
            <position x="560.3" y="3910.8" z="371.3" />
            <position x="558.3" y="3910.8" z="371.3" />
            <position x="556.3" y="3910.8" z="371.3" />
            <position x="554.3" y="3910.8" z="371.3" />
            <position x="552.3" y="3910.8" z="371.3" />
            <position x="550.3" y="3910.9" z="371.3" />
            <position x="548.3" y="3910.9" z="371.3" />
            <position x="546.3" y="3910.9" z="371.3" />
            <position x="544.3" y="3910.9" z="371.3" />
            <position x="542.3" y="3910.9" z="371.2" />
            <position x="540.3" y="3910.9" z="371.2" />
            <position x="538.3" y="3910.9" z="371.2" />
            <position x="536.3" y="3910.9" z="371.2" />
            <position x="534.3" y="3910.9" z="371.2" />
            <position x="532.3" y="3910.9" z="371.2" />
            <position x="530.3" y="3910.9" z="371.2" />
            <position x="528.3" y="3911.0" z="371.2" />
            <position x="526.3" y="3911.0" z="371.2" />
            <position x="524.3" y="3911.0" z="371.2" />
            <position x="522.3" y="3911.0" z="371.2" />
            <position x="520.3" y="3911.0" z="371.2" />
            <position x="518.3" y="3911.0" z="371.2" />
            <position x="516.3" y="3911.0" z="371.1" />
            <position x="514.3" y="3911.0" z="371.1" />
            <position x="512.3" y="3911.0" z="371.1" />
            <position x="510.3" y="3911.0" z="371.1" />
            <position x="508.3" y="3911.1" z="371.1" />
            <position x="506.3" y="3911.1" z="371.1" />
            <position x="504.3" y="3911.1" z="371.1" />
            <position x="502.3" y="3911.1" z="371.1" />
            <position x="500.3" y="3911.1" z="371.1" />
            <position x="498.3" y="3911.1" z="371.1" />
            <position x="496.3" y="3911.1" z="371.0" />
            <position x="494.3" y="3911.1" z="371.0" />
            <position x="492.3" y="3911.1" z="371.0" />
            <position x="490.3" y="3911.1" z="371.0" />
            <position x="488.3" y="3911.1" z="371.0" />
            <position x="486.3" y="3911.2" z="371.0" />
            <position x="484.3" y="3911.2" z="371.0" />
            <position x="482.3" y="3911.2" z="370.9" />
            <position x="480.3" y="3911.2" z="370.9" />
            <position x="478.3" y="3911.2" z="370.9" />
            <position x="476.3" y="3911.2" z="370.9" />
            <position x="474.3" y="3911.2" z="370.9" />
            <position x="472.3" y="3911.2" z="370.9" />
         </waypoints>
         <scenarios>
            <scenario name="HazardAtSideLane_1" type="HazardAtSideLane">
               <distance value="44" />
               <speed value="59" />
               <bicycle_drive_distance value="75" />
               <bicycle_speed value="11" />
               <trigger_point x="581.3" y="3910.7" yaw="179.7" z="371.3" />
            </scenario>
         </scenarios>
         <weathers>
            <weather cloudiness="100.0" fog_density="7.0" precipitation="100.0" precipitation_deposits="90.0" route_percentage="0" sun_altitude_angle="45.0" sun_azimuth_angle="-1.0" wetness="0.0" wind_intensity="100.0" />
            <weather cloudiness="100.0" fog_density="7.0" precipitation="100.0" precipitation_deposits="90.0" route_percentage="100" sun_altitude_angle="45.0" sun_azimuth_angle="-1.0" wetness="0.0" wind_intensity="100.0" />
         </weathers>
      </route>
</routes>
